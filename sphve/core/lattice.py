"""Initial particle set: a simple cubic lattice of fluid particles at (i + 1/2) dx and wall layers.

Each rank creates only the lattice sites whose unperturbed position it owns, and the optional
jitter is a hash of the global id, so the initial state does not depend on the number of ranks.
"""

import numpy as np

from ..bodies import spheres
from .state import FLUID, SPHERE, WALL

_M1 = np.uint64(0x9E3779B97F4A7C15)
_M2 = np.uint64(0xBF58476D1CE4E5B9)
_M3 = np.uint64(0x94D049BB133111EB)


def splitmix_uniform(keys, seed):
    """Uniform numbers in [-1, 1) from a splitmix64 hash of integer keys (counter-based, reproducible)."""
    with np.errstate(over="ignore"):
        z = keys.astype(np.uint64) + np.uint64(seed) * _M2 + _M1
        z = (z ^ (z >> np.uint64(30))) * _M2
        z = (z ^ (z >> np.uint64(27))) * _M3
        z = z ^ (z >> np.uint64(31))
    return (z >> np.uint64(11)).astype(np.float64) * (2.0 / 9007199254740992.0) - 1.0


def wall_layers(scene):
    """Boundary-particle layers per axis (0 along an axis without walls)."""
    layers = np.zeros(3, dtype=np.int64)
    for w in scene.walls:
        layers[w.axis] = w.layers
    return layers


def global_box(scene):
    """(lo, hi) of the whole simulated box: the fluid region plus the wall layers along each wall axis."""
    size = np.asarray(scene.domain.size, dtype=np.float64)
    thick = wall_layers(scene) * scene.domain.dx
    return -thick.astype(np.float64), size + thick


def lattice_counts(scene):
    """Number of lattice sites per direction in the fluid region."""
    size = np.asarray(scene.domain.size, dtype=np.float64)
    return np.rint(size / scene.domain.dx).astype(np.int64)


def n_lattice_sites(scene):
    """Lattice sites of the whole box, fluid and wall layers (ids below this are lattice particles)."""
    return int(np.prod(lattice_counts(scene) + 2 * wall_layers(scene)))


def build_particles(scene, sub_lo, sub_hi):
    """Owned particles of the subdomain [sub_lo, sub_hi) as a dict of arrays (positions, kinds, ids, ...).

    Lattice sites beyond a wall plane are wall particles. A site beyond two or three planes (an edge or
    corner of a closed box) belongs to the nearest plane, the one it is least deep behind: its body index
    is that plane's (2 k for the low and 2 k + 1 for the high wall of scene.walls[k]), and it moves with it.
    """
    dx = scene.domain.dx
    n = lattice_counts(scene)
    layers = wall_layers(scene)
    ext = n + 2 * layers
    first = -layers
    idx = []
    for d in range(3):
        k = np.arange(first[d], first[d] + ext[d])
        pos = (k + 0.5) * dx
        keep = (pos >= sub_lo[d]) & (pos < sub_hi[d])
        idx.append(k[keep])
    ii, jj, kk = np.meshgrid(idx[0], idx[1], idx[2], indexing="ij")
    lat = np.stack([ii.ravel(), jj.ravel(), kk.ravel()], axis=1)
    x = (lat + 0.5) * dx
    shifted = lat - first
    gid = (shifted[:, 0] * ext[1] + shifted[:, 1]) * ext[2] + shifted[:, 2]
    kind = np.full(len(x), FLUID, dtype=np.int8)
    body = np.full(len(x), -1, dtype=np.int32)
    v = np.zeros_like(x)
    if scene.walls:
        # depth behind each plane (in lattice units, >= 1 for a wall site; 0 in front of it)
        depth = np.zeros((len(x), 2 * len(scene.walls)), dtype=np.int64)
        for k, w in enumerate(scene.walls):
            ax = w.axis
            depth[:, 2 * k] = np.maximum(0, -lat[:, ax])
            depth[:, 2 * k + 1] = np.maximum(0, lat[:, ax] - n[ax] + 1)
        wall = depth.max(axis=1) > 0
        nearest = np.argmin(np.where(depth > 0, depth, np.iinfo(np.int64).max), axis=1)
        kind[wall] = WALL
        body[wall] = nearest[wall]
        vel = np.array([u for w in scene.walls for u in (w.velocity_low, w.velocity_high)], dtype=np.float64)
        v[wall] = vel[nearest[wall]]
    amp = scene.domain.jitter * dx
    if amp > 0:
        fluid = kind == FLUID
        for d in range(3):
            x[fluid, d] += amp * splitmix_uniform(gid[fluid] * 3 + d, scene.domain.seed)
    if scene.shear is not None and scene.shear.start == "linear":
        # the steady Lees-Edwards profile: v_x = rate (z - L_z/2), continuous across the sliding images
        v[:, 0] = scene.shear.rate * (x[:, 2] - 0.5 * scene.domain.size[2])
    out = {"x": x, "v": v, "kind": kind, "body": body, "gid": gid.astype(np.int64)}
    if scene.spheres:
        out = _with_spheres(scene, out, sub_lo, sub_hi, n_lattice_sites(scene))
    order = np.argsort(out["gid"], kind="stable")
    return {k: a[order] for k, a in out.items()}


def _with_spheres(scene, out, sub_lo, sub_hi, n_sites):
    """Drop the fluid sites inside spheres and append this subdomain's sphere boundary particles.

    Sphere particles get ids after all lattice sites (n_sites on), in sphere then shell order; the id is
    all a particle needs to find its body-frame offset (:meth:`SphereSet.offsets_of`).
    """
    lo, hi = global_box(scene)
    keep = spheres.remove_fluid_inside(scene, out["x"], out["kind"], FLUID, hi - lo)
    out = {k: a[keep] for k, a in out.items()}
    sp = spheres.sphere_particles(scene, sub_lo, sub_hi, n_sites, lo, hi - lo)
    n = len(sp["x"])
    sp["kind"] = np.full(n, SPHERE, dtype=np.int8)
    return {k: np.concatenate([out[k], sp[k]]) for k in out}
