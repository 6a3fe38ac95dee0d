"""Guards after every step: stop a run that is going wrong, on every rank together, with the reason.

One O(N) pass over each rank's rows (`physics.diagnostics.guard_scan`: non-finite values, a conformation
tensor that is not positive definite, the density error, the depth beyond a wall plane, the Mach number)
and one small Allreduce decide; only on a violation are the details (particle id, position) gathered.
Overlapping spheres are checked on the replicated sphere state (no communication). A violation raises
`GuardViolation`, which the runner turns into a last frame, ``checkpoint-guard.h5`` and exit status 3.

The automatic time step adapts to the acceleration limit (`TimeStepControl`); a fixed one above it stops
the run (the acceleration guard) unless time.force_dt.
"""

import math

import numpy as np

from ..core import state
from ..core.geometry import minimum_image
from ..physics.diagnostics import SCAN, GuardScale, guard_scan, sym3_min_eigenvalue
from . import logs
from .actions import Action
from .triggers import Every

#: Every guard and the likely remedy it names.
REMEDIES = {
    "non-finite": "a smaller dt (time.dt) or a higher sound speed (fluid.c_s)",
    "conformation": "a smaller dt (time.dt), more resolution (domain.dx), or a lower Weissenberg number "
                    "(fluid.relaxation_time)",
    "density": "a higher sound speed (fluid.c_s: a lower Mach number) or a smaller driving (body force, wall "
               "speed)",
    "wall": "a smaller dt (time.dt), a higher sound speed (fluid.c_s) or thicker walls (walls.layers)",
    "mach": "a higher sound speed (fluid.c_s), so that max|v|/c_s stays near 0.1, or a smaller driving",
    "overlap": "a stronger repulsion (repulsion.force, repulsion.tau), a larger lubrication.s_min or a "
               "smaller dt (time.dt)",
    "acceleration": "a smaller time.dt or the automatic one (time.dt = 0)",
}


class GuardViolation(Exception):
    """A guard fired: ``guard`` (a `REMEDIES` key), ``step``, ``time`` and a one-line ``detail``."""

    def __init__(self, guard, step, time, detail):
        self.guard, self.step, self.time, self.detail = guard, step, time, detail
        super().__init__(f"guard {guard!r} at step {step} (t = {time:.6g}): {detail}; likely remedy: "
                         f"{REMEDIES[guard]}")


def fluid_box(scene):
    """The fluid region along each wall axis, [0, L] (+-inf along periodic axes): lo, hi arrays."""
    lo = np.full(3, -np.inf)
    hi = np.full(3, np.inf)
    for w in scene.walls:
        lo[w.axis] = 0.0
        hi[w.axis] = scene.domain.size[w.axis]
    return lo, hi


class StepGuards(Action):
    """The guards of `REMEDIES` but acceleration, as a runner action after every step."""

    def __init__(self, sim):
        g = sim.scene.guards
        self.trigger = Every(steps=1, at_start=False)
        self.box = np.array(fluid_box(sim.scene))
        coef = sim.coef
        self.scale = GuardScale(state.FLUID, coef.mass, coef.mass / coef.dx**3, math.sqrt(coef.c_s2))
        dx = sim.scene.domain.dx
        # a guard fires when its scan value exceeds its bound
        self.bounds = np.array([0.5, 0.0, g.density_error, g.wall_margin * dx, g.mach])
        self.out = np.zeros(len(SCAN))
        self.where = np.zeros(len(SCAN), dtype=np.int64)
        self.no_c = np.zeros((0, 6))

    def __call__(self, sim):
        p = sim.p
        c = p["c"] if sim.polymer else self.no_c  # the scan reads c only with a polymer
        guard_scan(p["x"], p["v"], c, p["d"], p["kind"], self.scale, self.box, sim.polymer, self.out,
                   self.where)
        excess = np.where(np.isfinite(self.out), self.out - self.bounds, -np.inf)
        worst = sim.decomp.max_each(excess)  # one small Allreduce per step
        fired = [k for k in range(len(SCAN)) if worst[k] > 0]
        if fired:
            k = fired[0]  # the first in SCAN order: a NaN explains everything after it
            raise GuardViolation(SCAN[k], sim.step_count, sim.t, self._detail(sim, k, excess[k]))
        overlap = sphere_overlap(sim)
        if overlap is not None:
            raise GuardViolation("overlap", sim.step_count, sim.t, overlap)

    def _detail(self, sim, k, mine):
        """The worst particle of guard k over all ranks: its id, position and value (collective)."""
        p = sim.p
        i = self.where[k]
        row = np.full(6, -np.inf)
        if i >= 0 and mine > -np.inf:
            row = np.array([mine, float(p["gid"][i]), *p["x"][i], self.out[k]])
            if SCAN[k] == "conformation":
                row[5] = sym3_min_eigenvalue(*p["c"][i])
        rows = sim.decomp.allgather_rows(row)
        best = rows[np.argmax(rows[:, 0])]
        gid, pos, value = int(best[1]), best[2:5], best[5]
        at = f"particle {gid} at ({pos[0]:.6g}, {pos[1]:.6g}, {pos[2]:.6g})"
        what = {
            "non-finite": "has a non-finite position, velocity or conformation",
            "conformation": f"has a conformation tensor that is not positive definite (smallest eigenvalue "
                            f"{value:.4g})",
            "density": f"has a density error |rho - rho_0|/rho_0 = {value:.4g} above guards.density_error = "
                       f"{self.bounds[2]:g}",
            "wall": f"is {value / sim.dx:.3g} dx beyond a wall plane (guards.wall_margin = "
                    f"{self.bounds[3] / sim.dx:g} dx): it left the fluid through a wall",
            "mach": f"moves at Mach {value:.4g} (speed / c_s above guards.mach = {self.bounds[4]:g})",
        }[SCAN[k]]
        return f"{at} {what}"


def sphere_overlap(sim):
    """A one-line description of the first overlapping pair of spheres (or sphere and wall), or None."""
    s = sim.spheres
    if s is None:
        return None
    c, r = s.centre, s.radius
    if s.n > 1:
        # the minimum image with the Lees-Edwards offset (the image one box up z slides along x)
        d = minimum_image(c[:, None, :] - c[None, :, :], s.box_length, s.periodic, s.offset)
        gap = np.sqrt(np.einsum("ijk,ijk->ij", d, d)) - (r[:, None] + r[None, :])
        np.fill_diagonal(gap, np.inf)
        i, j = np.unravel_index(np.argmin(gap), gap.shape)
        if gap[i, j] < 0:
            i, j = min(i, j), max(i, j)
            return (f"spheres {i} and {j} overlap by {-gap[i, j]:.4g} (centres {np.round(c[i], 6).tolist()} "
                    f"and {np.round(c[j], 6).tolist()})")
    lo, hi = fluid_box(sim.scene)
    for k in range(s.n):
        for ax in range(3):
            if math.isfinite(lo[ax]) and min(c[k, ax] - lo[ax], hi[ax] - c[k, ax]) < r[k]:
                return (f"sphere {k} overlaps the wall normal to {'xyz'[ax]} (centre "
                        f"{np.round(c[k], 6).tolist()}, radius {r[k]:g})")
    return None


class TimeStepControl(Action):
    """After every step: an automatic dt shrinks to the acceleration limit when the accelerations demand
    it (a global decision: max|a| is reduced over the ranks), keeping the end of ``control`` (a
    `run.control.RunControl`) a whole number of steps; a fixed dt above it stops the run (the
    acceleration guard), or, with time.force_dt, is warned about once."""

    def __init__(self, sim, control):
        self.trigger = Every(steps=1, at_start=False)
        self.control = control
        self.warned = False
        self.changes = 0

    def __call__(self, sim):
        limit = sim.acceleration_limit()
        if not limit < sim.dt:
            return
        tm = sim.scene.time
        if tm.dt == 0:  # automatic: shrink, keeping t_end a whole number of steps
            left = self.control.time_left(sim)
            old = sim.dt
            sim.set_dt(left / math.ceil(left / limit) if left is not None and left > 0 else limit)
            self.changes += 1
            self.control.retime(sim)
            logs.get().info(f"step {sim.step_count}: dt {old:.4e} -> {sim.dt:.4e} (acceleration limit "
                            f"0.25 sqrt(h/max|a|), max|a| = {sim.max_accel:.4g})")
        elif tm.force_dt:
            if not self.warned:
                self.warned = True
                logs.get().warning(f"warning: step {sim.step_count}: max|a| = {sim.max_accel:.4g} sets an "
                                   f"acceleration limit {limit:.4e} below the forced dt = {sim.dt:.4e} "
                                   "(time.force_dt; reported once)")
        else:
            raise GuardViolation("acceleration", sim.step_count, sim.t,
                                 f"max|a| = {sim.max_accel:.4g} sets an acceleration limit {limit:.4e} below "
                                 f"the fixed time.dt = {sim.dt:.4e}")
