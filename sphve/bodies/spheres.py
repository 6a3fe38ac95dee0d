"""The rigid spheres of a scene: boundary particles at set-up, and the body state every rank replicates.

Each sphere's state (centre, velocity, angular velocity, orientation) is held identically on every rank;
only the force and torque sums need communication (one Allreduce for all spheres, PoF18 Eq. 7). Boundary
particles carry their body id; their global id indexes the replicated table of body-frame offsets, so no
per-particle offset array is stored or migrated. They are placed from the state after every move.
"""

import numpy as np

from ..core.geometry import minimum_image, wrap_periodic
from ..core.model import SphereTable
from ..core.state import FLUID, SPHERE
from ..physics.exclusion import exclude_from_spheres
from ..scene.schema import TORQUE_ARMS
from .rigid import advance_orientation, body_positions, sphere_mass_inertia, surface_velocity
from .shells import fluid_inside, sphere_shell_offsets

FREE, FIXED, PRESCRIBED = 0, 1, 2
_MOTION_CODE = {"free": FREE, "fixed": FIXED, "prescribed": PRESCRIBED}


def sphere_offsets(scene, sphere):
    """Body-frame offsets of one sphere's boundary particles; shells deeper than r_cut are left out."""
    depth = None if sphere.all_shells else scene.domain.cutoff
    return sphere_shell_offsets(sphere.radius, scene.domain.dx, depth, sphere.shells)


def remove_fluid_inside(scene, x, kind, fluid_code, box_length):
    """Mask of the particles to keep: lattice fluid sites inside any sphere (|r - R| <= a) are dropped."""
    keep = np.ones(len(x), dtype=bool)
    fluid = kind == fluid_code
    for s in scene.spheres:
        inside = fluid_inside(x, s.centre, s.radius, box_length, scene.periodic)
        keep &= ~(inside & fluid)
    return keep


def initial_motion(scene, sphere):
    """A sphere's initial (V, Omega): its given ones, plus for a free sphere under Lees-Edwards shear with
    ``shear.start = "linear"`` the affine motion of the fluid around it, u(R) = rate (z - L_z/2) e_x and
    Omega = rate/2 e_y (the free sphere's motion in Stokes flow), so the start has no impulse."""
    v, om = np.array(sphere.velocity, dtype=np.float64), np.array(sphere.omega, dtype=np.float64)
    sh = scene.shear
    if sh is not None and sh.start == "linear" and sphere.motion == "free":
        v[0] += sh.rate * (sphere.centre[2] - 0.5 * scene.domain.size[2])
        om[1] += 0.5 * sh.rate
    return v, om


def sphere_particles(scene, sub_lo, sub_hi, first_gid, box_lo, box_length):
    """Owned boundary particles of every sphere in [sub_lo, sub_hi): x, v, body and gid.

    Global ids run from ``first_gid`` in sphere order then shell order, so they do not depend on the ranks.
    """
    xs, vs, bodies, gids = [], [], [], []
    gid = first_gid
    per = np.asarray(scene.periodic)
    jump = scene.shear.rate * box_length[2] if scene.shear is not None else 0.0  # the offset is 0 at t = 0
    for k, s in enumerate(scene.spheres):
        off = sphere_offsets(scene, s)
        x = wrap_periodic(np.asarray(s.centre) + off, per, box_lo, box_length)
        own = np.all((x >= sub_lo) & (x < sub_hi), axis=1)
        idx = np.nonzero(own)[0]
        xs.append(x[idx])
        v0, om0 = initial_motion(scene, s)
        vs.append(surface_velocity(v0, om0, s.centre, x[idx], box_length, per, 0.0, jump))
        bodies.append(np.full(len(idx), k, dtype=np.int32))
        gids.append(gid + idx.astype(np.int64))
        gid += len(off)
    if not xs:
        return {"x": np.zeros((0, 3)), "v": np.zeros((0, 3)), "body": np.zeros(0, np.int32),
                "gid": np.zeros(0, np.int64)}
    return {"x": np.concatenate(xs), "v": np.concatenate(vs), "body": np.concatenate(bodies),
            "gid": np.concatenate(gids)}


class SphereSet:
    """Rigid-body state of all spheres (replicated on every rank) and the operations of one time step.

    Free spheres follow M dV/dt = F + F_ext, I dOmega/dt = T (physics.md 6); fixed ones never move;
    prescribed ones move with their given V and Omega. Integration is the velocity-Verlet split of
    [BCAM-CUDA]: half kick, drift (R += dt V, q <- exp(Omega dt) q), forces, half kick.
    """

    def __init__(self, scene, box_lo, box_length, first_gid, shear=None):
        sp = scene.spheres
        self.first_gid = first_gid
        # body-frame offsets of every sphere's boundary particles, in id order (a few KB per sphere)
        self.offsets = np.concatenate([sphere_offsets(scene, s) for s in sp]) if sp else np.zeros((0, 3))
        self.n = len(sp)
        self.box_lo = np.asarray(box_lo, dtype=np.float64)
        self.box_length = np.asarray(box_length, dtype=np.float64)
        self.periodic = np.asarray(scene.periodic, dtype=bool)
        self.radius = np.array([s.radius for s in sp], dtype=np.float64)
        self.cap = np.array([s.ratio_cap for s in sp], dtype=np.float64)
        self.floor = np.array([s.d_floor * scene.domain.dx for s in sp], dtype=np.float64)  # on d_A
        self.surface_point = np.array([s.noslip == "surface-point" for s in sp], dtype=np.bool_)
        self.arm = np.array([TORQUE_ARMS.index(s.torque_arm) for s in sp], dtype=np.int64)
        mi = [sphere_mass_inertia(s.density, s.radius) for s in sp]
        self.mass = np.array([m for m, _ in mi], dtype=np.float64)
        self.inertia = np.array([i for _, i in mi], dtype=np.float64)
        self.motion = np.array([_MOTION_CODE[s.motion] for s in sp], dtype=np.int64)
        self.f_ext = np.array([s.force for s in sp], dtype=np.float64).reshape(self.n, 3)
        self.centre = np.array([s.centre for s in sp], dtype=np.float64).reshape(self.n, 3)
        motion = [initial_motion(scene, s) for s in sp]
        self.velocity = np.array([v for v, _ in motion], dtype=np.float64).reshape(self.n, 3)
        self.omega = np.array([om for _, om in motion], dtype=np.float64).reshape(self.n, 3)
        self.quat = np.tile(np.array([1.0, 0.0, 0.0, 0.0]), (self.n, 1))
        self.force = np.zeros((self.n, 3))  # SPH force of the last evaluation (Eq. 7), summed over ranks
        self.torque = np.zeros((self.n, 3))
        self.free = self.motion == FREE
        self.moving = self.motion != FIXED
        self.rows = np.zeros(0, np.int64)  # this rank's sphere particles: valid until the next migration
        # the decomposition's Lees-Edwards shear (flow x, gradient z) or None: the images' offset and velocity
        # jump follow self.time
        self.shear = shear
        self.time = 0.0

    def set_time(self, t):
        """The time of the Lees-Edwards image offset (the simulation's clock; the drift advances it)."""
        self.time = float(t)

    @property
    def offset(self):
        """The x offset of the images one box up z (0 without shear)."""
        return self.shear.offset(self.box_length, self.time) if self.shear is not None else 0.0

    @property
    def jump(self):
        """The x velocity of the images one box up z relative to their source (0 without shear)."""
        return self.shear.jump(self.box_length) if self.shear is not None else 0.0

    def refresh(self, p):
        """Find this rank's sphere particles among the rows of ``p`` (after every migration)."""
        self.rows = np.nonzero(p["kind"] == SPHERE)[0]

    def table(self):
        """The `model.SphereTable` the boundary pass reads (views of the current state)."""
        return SphereTable(self.centre, self.radius, self.velocity, self.omega, self.cap, self.floor,
                           self.surface_point, self.arm, self.box_length, self.periodic, self.offset,
                           self.jump)

    def kick(self, dt_half):
        """V += dt/2 (F + F_ext)/M and Omega += dt/2 T/I for the free spheres."""
        f = self.free
        self.velocity[f] += dt_half * (self.force[f] + self.f_ext[f]) / self.mass[f, None]
        self.omega[f] += dt_half * self.torque[f] / self.inertia[f, None]

    def drift(self, dt):
        """R += dt V (wrapped into the box; across a Lees-Edwards boundary with the offset and velocity jump
        at the new time) and q <- exp(Omega dt) q for the spheres that move; the clock advances by dt."""
        self.time += dt
        m = self.moving
        if not m.any():
            return
        vel = self.velocity[m]
        self.centre[m] = wrap_periodic(self.centre[m] + dt * vel, self.periodic, self.box_lo, self.box_length,
                                       self.offset, vel, self.jump)
        self.velocity[m] = vel
        self.quat[m] = advance_orientation(self.quat[m], self.omega[m], dt)

    def offsets_of(self, gid):
        """Body-frame offsets r0 of the sphere boundary particles with global ids ``gid``."""
        return self.offsets[gid - self.first_gid]

    def place(self, x, v, body, gid, sel):
        """Set positions R + rot(q) r0 (wrapped) and velocities V + Omega x rot(q) r0 of the rows ``sel``."""
        if not len(sel):
            return
        b = body[sel]
        pos = body_positions(self.centre[b], self.quat[b], self.offsets_of(gid[sel]))
        x[sel] = wrap_periodic(pos, self.periodic, self.box_lo, self.box_length, self.offset)
        self.set_velocities(x, v, body, sel)

    def set_velocities(self, x, v, body, sel):
        """Rigid-body velocities V + Omega x (r - R) (minimum image) of the rows ``sel`` at positions x."""
        if not len(sel):
            return
        b = body[sel]
        v[sel] = surface_velocity(self.velocity[b], self.omega[b], self.centre[b], x[sel], self.box_length,
                                  self.periodic, self.offset, self.jump)

    def local_force_torque(self, x, force, body, sel):
        """This rank's [F, T] (n, 6) from the forces on its owned boundary particles ``sel`` (Eq. 7):
        ``force`` (rows, 3), or (rows, 6) with the moment that moves each reaction's lever arm from the
        boundary particle to the point of `Sphere.torque_arm` in the last three columns."""
        out = np.zeros((self.n, 6))
        if not len(sel):
            return out
        b = body[sel]
        f = force[sel, :3]
        rel = minimum_image(x[sel] - self.centre[b], self.box_length, self.periodic, self.offset)
        t = np.cross(rel, f)
        if force.shape[1] == 6:
            t += force[sel, 3:]
        for j in range(3):
            out[:, j] = np.bincount(b, weights=f[:, j], minlength=self.n)
            out[:, 3 + j] = np.bincount(b, weights=t[:, j], minlength=self.n)
        return out

    def set_force_torque(self, total):
        """Store the rank-summed [F, T] (n, 6)."""
        self.force[:] = total[:, :3]
        self.torque[:] = total[:, 3:]

    def near_other_solid(self, r_cut, walls=None):
        """Per sphere: whether another sphere (any periodic or sheared image) or a wall plane comes within
        r_cut of its surface, i.e. whether its boundary particles can see another solid's."""
        near = np.zeros(self.n, dtype=np.bool_)
        if self.n > 1:
            dr = minimum_image(self.centre[None, :, :] - self.centre[:, None, :], self.box_length,
                               self.periodic, self.offset)
            gap = np.linalg.norm(dr, axis=-1) - self.radius[:, None] - self.radius[None, :]
            np.fill_diagonal(gap, np.inf)
            near |= (gap < r_cut).any(axis=1)
        if walls is not None and len(walls.point):
            rel = self.centre[:, None, :] - walls.point[None, :, :]
            dist = np.abs((rel * walls.normal[None, :, :]).sum(-1))
            near |= (dist - self.radius[:, None] < r_cut).any(axis=1)
        return near

    def max_acceleration(self):
        """Largest |(F + F_ext)/M| over the free spheres (for the acceleration time-step limit)."""
        if not self.free.any():
            return 0.0
        a = (self.force[self.free] + self.f_ext[self.free]) / self.mass[self.free, None]
        return float(np.sqrt(np.einsum("ij,ij->i", a, a).max()))


class SphereGroup:
    """The spheres' share of the integrator's step (`integrator.VelocityVerlet`): the rigid bodies take
    the fluid's split, half kick, drift (their particles placed from the new state), half kick.

    ``position_terms`` are terms with position-dependent forces on the spheres (the repulsion of Eq. 9):
    the drift then integrates them by velocity-Verlet sub-steps, as many as the terms ask for.
    """

    def __init__(self, spheres, position_terms=(), exclusion=False):
        self.spheres = spheres
        self.position_terms = list(position_terms)
        self.exclusion = exclusion  # fluid.exclusion = "reflect": no fluid row left inside a sphere
        self.excluded = 0
        self._f = np.zeros((spheres.n, 3))
        self._g = np.zeros((spheres.n, 3))

    def kick(self, sim, h):
        with sim.timers("rigid bodies"):
            self.spheres.kick(h)

    def _position_forces(self, sim):
        self._f[:] = 0.0
        for t in self.position_terms:
            t.position_forces(sim, self.spheres.centre, self._g)
            self._f += self._g
        return self._f

    def drift(self, sim, dt):
        s, p = self.spheres, sim.p
        s.set_time(sim.t)  # each sub-drift advances it: the Lees-Edwards wraps use the offset they end at
        with sim.timers("rigid bodies"):
            if self.position_terms:
                n = max(t.substeps(sim, dt) for t in self.position_terms)
                h = dt / n
                free = s.free
                inv_m = 1.0 / s.mass[free, None]
                f = self._position_forces(sim)
                for _ in range(n):  # velocity Verlet in the position forces
                    s.velocity[free] += 0.5 * h * f[free] * inv_m
                    s.drift(h)
                    f = self._position_forces(sim)
                    s.velocity[free] += 0.5 * h * f[free] * inv_m
            else:
                s.drift(dt)
            s.place(p["x"], p["v"], p["body"], p["gid"], s.rows)  # predicted V, Omega
            if self.exclusion:
                self.excluded = exclude_from_spheres(p["x"], p["kind"], sim.n_owned, FLUID, s.centre,
                                                     s.radius, (s.box_length, s.periodic, s.offset))

    def settle(self, sim):
        s, p = self.spheres, sim.p
        with sim.timers("rigid bodies"):
            s.set_velocities(p["x"], p["v"], p["body"], s.rows)

    def refresh(self, sim):
        self.spheres.refresh(sim.p)

    def max_acceleration(self, sim):
        return self.spheres.max_acceleration()
