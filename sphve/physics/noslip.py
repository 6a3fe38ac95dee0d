"""Morris et al. (1997) no-slip: the relative velocity a fluid particle sees from a boundary particle."""

import numpy as np
from numba import njit

from ..core.geometry import image_of_centre


@njit(inline="always", cache=True)
def wall_relative_velocity(xi, xj, vi, walls, k):
    """v_A - v_B = beta (v_A - v_w), beta = 1 + min(cap, d_B/max(d_A, floor)) (cap 0.5, no floor in
    Morris 1997; Sec. II.B).

    beta = 1 if A has entered the wall (d_A <= 0). ``walls`` is the `model.WallTable`, k the wall's row.
    """
    point, normal, vw = walls.point[k], walls.normal[k], walls.vel[k]
    cap, floor = walls.cap[k], walls.floor[k]
    da = (xi[0] - point[0]) * normal[0] + (xi[1] - point[1]) * normal[1] + (xi[2] - point[2]) * normal[2]
    if da <= 0.0:
        beta = 1.0
    else:
        db = (point[0] - xj[0]) * normal[0] + (point[1] - xj[1]) * normal[1] + (point[2] - xj[2]) * normal[2]
        ratio = db / max(da, floor)
        if ratio > cap:
            ratio = cap
        elif ratio < -cap:
            ratio = -cap
        beta = 1.0 + ratio
    return beta * (vi[0] - vw[0]), beta * (vi[1] - vw[1]), beta * (vi[2] - vw[2])


@njit(inline="always", cache=True)
def sphere_relative_velocity(xi, xj, vi, sph, k):
    """v_A - v_B for fluid A and boundary particle B of a sphere (Morris 1997 extended to rigid bodies).

    ratio = min(d_B/max(d_A, floor), cap) (also >= -cap), d_A = |r_A - R| - a, d_B = a - (r_B - R).n.
    Two forms:
    rigid-frame (default): the velocity relative to the rigid-body field u(r) = V + Omega x (r - R) is
      mirrored, v_B = u(r_B) - ratio (v_A - u(r_A)); rigid co-rotation of fluid and sphere is force-free.
    surface-point (physics.md 3.2, Bian et al. 2012): v_B = v_s - ratio (v_A - v_s), v_s = V + Omega x (a n);
      it adds a spurious torque of relative size ~ r_cut/a on a rotating sphere (docs/validation.md).
    Both equal the planar formula for a sphere that does not rotate. If A is inside the sphere,
    v_B = u(r_B). The centre image is the one nearest B, so ghost copies see the right sphere.
    Returns v_A - v_B and the pair velocity without the rigid rotation across the pair,
    (1 + ratio)(v_A - u(r_A)) = v_A - v_B - Omega x (r_A - r_B) in the rigid-frame form (the same as
    v_A - v_B in the surface-point form): the velocity that Morris's full-vector viscous force uses, so
    that rigid co-rotation of fluid and sphere is force-free under it too (issue 11). ``sph`` is the
    `model.SphereTable`, k the sphere's row.
    """
    centre, radius, omega = sph.centre[k], sph.radius[k], sph.omega[k]
    rx, ry, rz, up = image_of_centre(xj, centre, sph.box_length, sph.periodic, sph.offset)
    vel = (sph.vel[k, 0] + up * sph.jump, sph.vel[k, 1], sph.vel[k, 2])  # the image's velocity
    bx = xj[0] - rx
    by = xj[1] - ry
    bz = xj[2] - rz
    # v_A minus the rigid-body velocity at B
    ubx = vi[0] - (vel[0] + omega[1] * bz - omega[2] * by)
    uby = vi[1] - (vel[1] + omega[2] * bx - omega[0] * bz)
    ubz = vi[2] - (vel[2] + omega[0] * by - omega[1] * bx)
    nx = xi[0] - rx
    ny = xi[1] - ry
    nz = xi[2] - rz
    dist = np.sqrt(nx * nx + ny * ny + nz * nz)
    da = dist - radius
    # w_A = v_A - u(r_A), the velocity relative to the rigid body at A
    wx = vi[0] - (vel[0] + omega[1] * nz - omega[2] * ny)
    wy = vi[1] - (vel[1] + omega[2] * nx - omega[0] * nz)
    wz = vi[2] - (vel[2] + omega[0] * ny - omega[1] * nx)
    inv_dist = 1.0 / dist if dist > 0.0 else 0.0  # dist > a > 0 wherever it is used
    s = radius * inv_dist
    sx = vi[0] - (vel[0] + s * (omega[1] * nz - omega[2] * ny))
    sy = vi[1] - (vel[1] + s * (omega[2] * nx - omega[0] * nz))
    sz = vi[2] - (vel[2] + s * (omega[0] * ny - omega[1] * nx))
    inv_den = 1.0 / max(da, sph.floor[k]) if da > 0.0 else 0.0
    return sphere_pair_velocity((bx, by, bz), (nx, ny, nz), (ubx, uby, ubz), (wx, wy, wz), (sx, sy, sz), da,
                                inv_dist, inv_den, radius, sph.cap[k], sph.surface_point[k])


@njit(inline="always", cache=True)
def sphere_pair_velocity(b, n, vub, w, vs, da, inv_dist, inv_den, radius, cap, surface_point):
    """The two velocities of `sphere_relative_velocity` from its parts: b = r_B - R and n = r_A - R (R the
    centre image), vub = v_A - u(r_B), w = v_A - u(r_A), vs = v_A - v_s (the surface point), d_A = da,
    1/|n|, 1/max(d_A, floor). The boundary pass computes the parts that depend on A and the sphere only
    once per fluid particle and sphere."""
    if da <= 0.0:
        return vub[0], vub[1], vub[2], w[0], w[1], w[2]
    ratio = (radius - (b[0] * n[0] + b[1] * n[1] + b[2] * n[2]) * inv_dist) * inv_den
    if ratio > cap:
        ratio = cap
    elif ratio < -cap:
        ratio = -cap
    beta = 1.0 + ratio
    if surface_point:
        ux, uy, uz = beta * vs[0], beta * vs[1], beta * vs[2]
        return ux, uy, uz, ux, uy, uz
    # v_A - v_B = w_A + u(r_A) - u(r_B) + ratio w_A
    return (vub[0] + ratio * w[0], vub[1] + ratio * w[1], vub[2] + ratio * w[2],
            beta * w[0], beta * w[1], beta * w[2])
