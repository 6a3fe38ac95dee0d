"""Boundary particles of a rigid sphere: concentric shells r_m = a - (m - 1/2) dx (physics.md 3.4).

Two placements of the points on a shell, with the same count per shell:

- "rings" ([BCAM-SPH] placement "psfdrm", colloid_create_boundary_particle_3D_sphere.F90, placement 5;
  roundings half away from zero like Fortran NINT): polar rings about the body z axis, the authors' code
  and ``model = "paper"``. The rings carry a preferred axis: a uniform pressure on them leaves an
  anisotropic stress of about 1e-2 p phi that turns with the sphere (docs/validation.md).
- "fibonacci" (the default model's): a spherical Fibonacci spiral per shell, nudged until its mean is
  zero and its second moment isotropic, each shell turned by its own fixed rotation so that the shells
  share no axis; the static anisotropic stress drops to about 3e-4 p phi.
"""

import functools

import numpy as np

from sphve.bodies.rigid import quat_normalise, quat_rotate
from sphve.core.geometry import minimum_image
from sphve.scene.schema import SHELL_PLACEMENTS


def _nint(x):
    """Round half away from zero like Fortran NINT (x >= 0), not numpy's round-half-to-even."""
    return int(np.floor(x + 0.5))


def _shell_points(r, dx):
    """Points on a shell of radius r: two poles plus polar rings of round(2 pi r sin(phi)/dx) points each."""
    n_phi = _nint(np.pi * r / dx)
    if n_phi == 0:
        return np.zeros((1, 3))
    pts = [np.array([[0.0, 0.0, r]]), np.array([[0.0, 0.0, -r]])]
    for k in range(1, n_phi):
        # sin and cos from the nearer pole, so rings k and n_phi - k are exact mirror images (zero mean).
        kk = min(k, n_phi - k)
        sin_phi = np.sin(kk * np.pi / n_phi)
        cos_phi = np.cos(kk * np.pi / n_phi) * (1.0 if k <= n_phi - k else -1.0)
        if 2 * k == n_phi:
            cos_phi = 0.0
        n_theta = max(1, _nint(2.0 * np.pi * r * sin_phi / dx))
        theta = 2.0 * np.pi * np.arange(n_theta) / n_theta
        ring = np.empty((n_theta, 3))
        ring[:, 0] = r * sin_phi * np.cos(theta)
        ring[:, 1] = r * sin_phi * np.sin(theta)
        ring[:, 2] = r * cos_phi
        pts.append(ring)
    return np.concatenate(pts)


_GOLDEN_ANGLE = np.pi * (3.0 - np.sqrt(5.0))
#: Seed of the fixed turn of each "fibonacci" shell (shell m uses the stream [SHELL_SEED, m]).
SHELL_SEED = 20180628


def _fibonacci_unit(n):
    """n points z_k = 1 - (2k + 1)/n, azimuth k times the golden angle: a near-uniform cover of the sphere."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    s = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    t = _GOLDEN_ANGLE * k
    return np.stack([s * np.cos(t), s * np.sin(t), z], axis=1)


def _balanced(u, tol=1e-13, max_sweeps=100):
    """Unit vectors u moved (few 1e-3 of their spacing) until their mean is zero and their second moment
    isotropic: alternately centred and mapped by S^(-1/2) (S the second moment scaled to trace 1), each
    time back onto the sphere. A uniform pressure on the shell then exerts no net force and pushes equally
    along every axis. Converges in about 25 sweeps from 32 points up; tiny shells keep the best reached."""
    for _ in range(max_sweeps):
        u = u - u.mean(axis=0)
        u /= np.linalg.norm(u, axis=1)[:, None]
        w, V = np.linalg.eigh(u.T @ u / len(u))
        u = u @ (V @ np.diag((w / w.mean()) ** -0.5) @ V.T)
        u /= np.linalg.norm(u, axis=1)[:, None]
        if max(np.abs(u.T @ u / len(u) - np.eye(3) / 3).max(), np.abs(u.mean(axis=0)).max()) < tol:
            break
    return u


def _turn(m):
    """The fixed turn of shell m: a uniformly random unit quaternion from the stream [SHELL_SEED, m]."""
    return quat_normalise(np.random.default_rng([SHELL_SEED, m]).normal(size=4))


def _fibonacci_shell(r, dx, m):
    """Shell m (1-based) of radius r: as many points as the ring placement puts there, on a turned,
    isotropised Fibonacci spiral."""
    n = len(_shell_points(r, dx))
    if n == 1:
        return np.zeros((1, 3))
    return r * quat_rotate(_turn(m), _balanced(_fibonacci_unit(n)))


def shell_radii(radius, dx, depth=None):
    """Shell radii r_m = a - (m - 1/2) dx, m = 1, 2, ..., that are > 0 and, with depth, > a - depth."""
    n = int(np.ceil(radius / dx - 0.5))
    r = radius - (np.arange(1, n + 1) - 0.5) * dx
    r = r[r > 0.0]
    if depth is not None:
        r = r[r > radius - depth]
    return r


def sphere_shell_offsets(radius, dx, depth=None, placement="rings"):
    """Body-frame offsets (M, 3) of the boundary particles filling a sphere of the given radius.

    depth = r_cut keeps only shells within r_cut of the surface, since deeper ones never see fluid;
    placement is "rings" or "fibonacci" (module docstring). A fresh array: callers may modify it.
    """
    return _offsets(float(radius), float(dx), None if depth is None else float(depth), placement).copy()


@functools.lru_cache(maxsize=64)
def _offsets(radius, dx, depth, placement):
    """Cached body of `sphere_shell_offsets` (a suspension builds the same sphere many times)."""
    if placement not in SHELL_PLACEMENTS:
        raise ValueError(f"shell placement {placement!r} is not one of {SHELL_PLACEMENTS}")
    radii = shell_radii(radius, dx, depth)
    if radii.size == 0:
        return np.zeros((0, 3))
    if placement == "rings":
        return np.concatenate([_shell_points(r, dx) for r in radii])
    # shell m counts from the surface (radii start at m = 1): a shallow sphere has the full one's outer shells
    return np.concatenate([_fibonacci_shell(r, dx, m) for m, r in enumerate(radii, 1)])


def fluid_inside(positions, centre, radius, box_length=None, periodic=None):
    """Mask of positions (N, 3) with |r - R| <= radius (minimum image): lattice sites the sphere replaces."""
    dr = minimum_image(np.asarray(positions, dtype=np.float64) - np.asarray(centre, dtype=np.float64),
                       box_length, periodic)
    return np.einsum("ij,ij->i", dr, dr) <= radius * radius
