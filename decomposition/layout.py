"""Choice of the Cartesian process grid (slab, box or auto) for a box, a rank count and a ghost width."""

import numpy as np
from mpi4py import MPI

AXES = "xyz"


class DecompositionError(ValueError):
    """Raised when a box, a process grid or a ghost width cannot give a valid decomposition."""


#: Relative round-off allowed when a subdomain is exactly as wide as the ghost layer (1.2 / 3 vs 0.4).
_ROUND_OFF = 1e-12


def _at_least(width, ghost_width):
    """width >= ghost_width up to round-off."""
    return width >= ghost_width * (1.0 - _ROUND_OFF)


def _fits(length, dims, ghost_width):
    """True where splitting each direction into ``dims`` parts keeps subdomains at least ghost_width wide."""
    return [d == 1 or _at_least(length[i] / d, ghost_width) for i, d in enumerate(dims)]


def slab_dims(size, length, ghost_width):
    """All ranks along the longest direction that can hold them (x first on ties), else the longest one."""
    can = [_at_least(length[i] / size, ghost_width) for i in range(3)]
    cand = [i for i in range(3) if can[i]] or [0, 1, 2]
    best = max(cand, key=lambda i: (length[i], -i))
    dims = [1, 1, 1]
    dims[best] = size
    return dims


def box_dims(size):
    """MPI.Compute_dims over all three directions."""
    return list(MPI.Compute_dims(size, 3))


def auto_dims(size, length, ghost_width):
    """Box-like grid that never splits a direction below ghost_width, larger factors on longer directions.

    Directions too thin to be cut in two are pinned to 1; if the result is still too thin, use a slab.
    """
    fixed = [0 if _at_least(length[i] / 2, ghost_width) else 1 for i in range(3)]
    free = [i for i in range(3) if fixed[i] == 0]
    if free:
        factors = sorted(MPI.Compute_dims(size, len(free)), reverse=True)
        order = sorted(free, key=lambda i: (-length[i], i))  # stable: a cube gets Compute_dims' order
        dims = [1, 1, 1]
        for i, f in zip(order, factors, strict=True):
            dims[i] = f
        if all(_fits(length, dims, ghost_width)):
            return dims
    return slab_dims(size, length, ghost_width)


def explicit_dims(size, dims):
    """User-given (px, py, pz); zero entries are filled by MPI.Compute_dims, the product must equal size."""
    dims = [int(d) for d in dims]
    if len(dims) != 3 or any(d < 0 for d in dims):
        raise DecompositionError(f"dims must be three non-negative integers, got {dims}")
    fixed = int(np.prod([d for d in dims if d > 0]))
    if 0 in dims:
        if size % fixed:
            raise DecompositionError(f"dims {dims}: {size} ranks are not divisible by the fixed {fixed}")
        dims = list(MPI.Compute_dims(size, dims))
    if int(np.prod(dims)) != size:
        raise DecompositionError(
            f"dims {dims} has product {int(np.prod(dims))} but the communicator has {size} ranks")
    return dims


def choose_dims(size, length, ghost_width, layout="auto", dims=None):
    """Process grid for ``size`` ranks: explicit ``dims`` if given, else by ``layout`` (slab, box, auto)."""
    if dims is not None:
        return explicit_dims(size, dims)
    if layout == "slab":
        return slab_dims(size, length, ghost_width)
    if layout == "box":
        return box_dims(size)
    if layout == "auto":
        return auto_dims(size, length, ghost_width)
    raise DecompositionError(f"unknown layout {layout!r}: use 'slab', 'box' or 'auto'")


def check_dims(dims, length, periodic, ghost_width):
    """Raise DecompositionError if a subdomain (or a periodic box length) is thinner than ghost_width."""
    for i in range(3):
        if dims[i] > 1 and not _at_least(length[i] / dims[i], ghost_width):
            raise DecompositionError(
                f"direction {AXES[i]}: {dims[i]} ranks over length {length[i]:g} give subdomains "
                f"{length[i] / dims[i]:g} wide, thinner than ghost_width {ghost_width:g}"
            )
        if dims[i] == 1 and periodic[i] and not _at_least(length[i], ghost_width):
            raise DecompositionError(
                f"direction {AXES[i]}: periodic box length {length[i]:g} is smaller than "
                f"ghost_width {ghost_width:g}"
            )
