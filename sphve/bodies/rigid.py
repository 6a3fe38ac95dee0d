"""Rigid-body kinematics of spheres: mass, quaternions, surface velocity, force and torque (physics.md 6).

Quaternions are float64 arrays (w, x, y, z) in the last axis; all functions broadcast over leading axes.
"""

import numpy as np

from ..core.geometry import minimum_image

#: Below this rotation angle sin(|phi|/2)/|phi| is evaluated by its Taylor series.
_SMALL_ANGLE = 1e-3


def sphere_mass_inertia(rho_s, radius):
    """Mass M = rho_s 4/3 pi a^3 and moment of inertia I = 2/5 M a^2 of a solid sphere (physics.md 6)."""
    mass = rho_s * 4.0 / 3.0 * np.pi * radius**3
    return mass, 0.4 * mass * radius**2


def quat_mul(p, q):
    """Hamilton product p (x) q = (p0 q0 - p.q, p0 q + q0 p + p x q), so rotating by q then p is p (x) q."""
    p = np.asarray(p, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    p0, pv = p[..., :1], p[..., 1:]
    q0, qv = q[..., :1], q[..., 1:]
    w = p0 * q0 - np.sum(pv * qv, axis=-1, keepdims=True)
    v = p0 * qv + q0 * pv + np.cross(pv, qv)
    return np.concatenate([w, v], axis=-1)


def quat_normalise(q):
    """Return q / |q|, removing the norm drift accumulated by repeated products."""
    q = np.asarray(q, dtype=np.float64)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quat_from_rotation_vector(phi):
    """Unit quaternion of the rotation by |phi| about phi/|phi|; identity at 0, series for tiny angles."""
    phi = np.asarray(phi, dtype=np.float64)
    angle = np.linalg.norm(phi, axis=-1, keepdims=True)
    small = angle < _SMALL_ANGLE
    safe = np.where(small, 1.0, angle)
    a2 = angle * angle
    # sin(x/2)/x = 1/2 - x^2/48 + x^4/3840 - ...; truncation error < 1e-21 below _SMALL_ANGLE.
    s = np.where(small, 0.5 - a2 / 48.0 + a2 * a2 / 3840.0, np.sin(0.5 * safe) / safe)
    return np.concatenate([np.cos(0.5 * angle), s * phi], axis=-1)


def quat_rotate(q, v):
    """Rotate vectors v (N, 3) by the unit quaternion q, i.e. the vector part of q (0, v) q^-1."""
    q = np.asarray(q, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    w, u = q[..., :1], q[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def advance_orientation(q, omega, dt):
    """Orientation after a step dt at lab-frame angular velocity omega: exp(omega dt) (x) q, renormalised.

    This is the [BCAM-CUDA] velocity-Verlet update dq = (cos(|w|dt/2), sin(|w|dt/2) w/|w|), q <- dq (x) q.
    """
    dq = quat_from_rotation_vector(np.asarray(omega, dtype=np.float64) * dt)
    return quat_normalise(quat_mul(dq, q))


def surface_velocity(V, Omega, R, points, box_length=None, periodic=None, offset=0.0, jump=0.0):
    """Rigid-body velocity V + Omega x (r - R) at points (N, 3), which the no-slip condition imposes.

    With box_length and periodic given, r - R uses the minimum image (points may be wrapped into the box);
    under Lees-Edwards shear the centre image k boxes up z moves k ``jump`` faster along x.
    """
    rel, k = minimum_image(np.asarray(points, dtype=np.float64) - np.asarray(R, dtype=np.float64),
                           box_length, periodic, offset, counts=True)
    u = np.asarray(V, dtype=np.float64) + np.cross(np.asarray(Omega, dtype=np.float64), rel)
    u[..., 0] += k * jump
    return u


def body_positions(R, q, offsets):
    """Lab positions R + rot(q) r0 of body-frame offsets r0 (N, 3); wrapping into the box is the caller's."""
    return np.asarray(R, dtype=np.float64) + quat_rotate(q, offsets)


def force_torque(positions, forces, R, box_length=None, periodic=None):
    """Total force and torque about R of forces f_j at positions r_j (PoF18 Eq. 7, minimum-image r_j - R).

    Returned as [Fx, Fy, Fz, Tx, Ty, Tz] so that several bodies pack into one buffer for a single Allreduce.
    """
    forces = np.asarray(forces, dtype=np.float64).reshape(-1, 3)
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    rel = minimum_image(positions - np.asarray(R, dtype=np.float64), box_length, periodic)
    out = np.empty(6)
    out[:3] = forces.sum(axis=0)
    out[3:] = np.cross(rel, forces).sum(axis=0)
    return out
