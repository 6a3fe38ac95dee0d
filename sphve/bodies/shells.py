"""Boundary particles of a rigid sphere: concentric shells, [BCAM-SPH] placement "psfdrm" (physics.md 3.4).

Source: BCAM-SPH colloid_create_boundary_particle_3D_sphere.F90 (placement 5). Roundings are half away from
zero, like Fortran NINT.
"""

import numpy as np

from sphve.bodies.rigid import minimum_image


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


def shell_radii(radius, dx, depth=None):
    """Shell radii r_m = a - (m - 1/2) dx, m = 1, 2, ..., that are > 0 and, with depth, > a - depth."""
    n = int(np.ceil(radius / dx - 0.5))
    r = radius - (np.arange(1, n + 1) - 0.5) * dx
    r = r[r > 0.0]
    if depth is not None:
        r = r[r > radius - depth]
    return r


def sphere_shell_offsets(radius, dx, depth=None):
    """Body-frame offsets (M, 3) of the boundary particles filling a sphere of the given radius.

    depth = r_cut keeps only shells within r_cut of the surface, since deeper ones never see fluid.
    """
    radii = shell_radii(radius, dx, depth)
    if radii.size == 0:
        return np.zeros((0, 3))
    return np.concatenate([_shell_points(r, dx) for r in radii])


def fluid_inside(positions, centre, radius, box_length=None, periodic=None):
    """Mask of positions (N, 3) with |r - R| <= radius (minimum image): lattice sites the sphere replaces."""
    dr = minimum_image(np.asarray(positions, dtype=np.float64) - np.asarray(centre, dtype=np.float64),
                       box_length, periodic)
    return np.einsum("ij,ij->i", dr, dr) <= radius * radius
