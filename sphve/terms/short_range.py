"""The short-range sphere term: lubrication as a split operator, repulsion as a position force of the drift.

Placement in the step (`integrator.VelocityVerlet`):
  kick(dt/2) [SPH force and torque]; L(dt/2) at R^n; drift(dt) with the repulsion integrated by
  velocity-Verlet sub-steps; L(dt/2) at R^{n+1}; [SPH rates]; kick(dt/2).
L(h) is the pairwise backward-Euler lubrication update (exact for the frozen two-body problem) swept over
all close pairs; the number of sweeps adapts until two successive counts agree to ``tolerance``. The
composition is symmetric (Strang), so the sphere step stays second order in dt where L is accurate;
backward Euler itself is first order in h, which the adaptive sweeps and the frozen coefficients bound
(the measured order on squeeze-pair is in docs/validation.md).
"""

import math

import numpy as np

from ..bodies import calibration
from ..physics.shortrange import (
    Bodies,
    Pairs,
    Planes,
    ShortRangeCoef,
    approach_limit,
    close_pairs,
    lubrication_geometry,
    lubrication_solve,
    repulsion_forces,
    repulsion_stiffness,
    repulsion_virial,
    wall_pairs,
)
from ..physics.spin_lubrication import lubrication_solve_spin, pair_arms

#: The repulsion sub-step resolves the fastest pair oscillation by this fraction of a period / 2 pi.
SUBSTEP_OMEGA = 0.1
#: ... and moves no close pair by more than this fraction of its gap per sub-step.
SUBSTEP_GAP = 0.1
MAX_SUBSTEPS = 100_000


def coefficients(scene):
    """The `ShortRangeCoef` of a scene (lengths absolute)."""
    lub, rep, fl, dx = scene.lubrication, scene.repulsion, scene.fluid, scene.domain.dx
    a_mean = float(np.mean([s.radius for s in scene.spheres])) if scene.spheres else 1.0
    unit = dx if lub.cutoff_unit == "dx" else a_mean
    cut_n = lub.cutoff * unit if lub.enabled else 0.0
    eta = fl.eta if lub.viscosity == "total" else fl.eta_s
    k = ShortRangeCoef(eta, cut_n, lub.tangential_fraction * cut_n, lub.s_min,
                       bool(lub.walls and lub.enabled), rep.force, rep.tau, rep.cut, rep.s_min,
                       bool(rep.walls and rep.force > 0), torques=bool(lub.torques))
    if lub.enabled and lub.form == "calibrated" and scene.spheres:
        pair, wall, tan = calibration.tables(scene)
        k = k._replace(calibrated=True, pair_s=pair.s, pair_sig=pair.sigma, wall_s=wall.s,
                       wall_sig=wall.sigma, taper0=pair.taper0, taper1=pair.taper1)
        if tan is not None:
            k = k._replace(tan_s=tan.s, tan_sig=tan.sigma)
    return k


def lubrication_reach(k):
    """The largest gap at which lubrication acts: the cut-offs, or the calibrated taper's end."""
    return max(k.cut_n, k.cut_t, k.taper1 if k.calibrated else 0.0)


def needed(scene):
    """Whether a scene has any short-range interaction to compute."""
    lub, rep = scene.lubrication, scene.repulsion
    pairs = len(scene.spheres) >= 2 and (lub.enabled or rep.force > 0)
    walls = bool(scene.walls) and bool(scene.spheres) and ((lub.enabled and lub.walls) or
                                                            (rep.force > 0 and rep.walls))
    return pairs or walls


class ShortRange:
    """Lubrication (``split``) and repulsion (``position_forces``/``substeps``) between the spheres and,
    where enabled, between spheres and walls. Counts: ``sweeps`` (last), ``substeps_last``; `take_min_gap`."""

    phase = "short range"

    def __init__(self, scene, coef):
        self.k = coefficients(scene)
        self.tolerance = scene.lubrication.tolerance
        self.max_sweeps = scene.lubrication.max_sweeps
        self.sweeps = 1
        self.limited = 0  # pairs whose approach the last split limited (`approach_limit`)
        self.substeps_last = 1
        self.min_gap = np.inf
        self.walls = coef.walls
        self.reach_lub = lubrication_reach(self.k)
        self.reach_rep = self.k.rep_cut / self.k.tau if self.k.rep_force > 0 else 0.0
        self._rep = np.zeros((len(scene.spheres), 3))
        self._pair_cache = None
        self._virial = scene.shear is not None  # the stress is asked for under Lees-Edwards shear only
        self._lub_virial = np.zeros((3, 3))  # sum of r_ij (x) J_ij over the splits since `take_virial`
        self._lub_time = 0.0

    # --- geometry ----------------------------------------------------------------------------------------
    def take_min_gap(self):
        """The smallest sphere-sphere or sphere-wall gap seen since the last call (inf if none was close)."""
        gap, self.min_gap = self.min_gap, np.inf
        return gap

    def _planes(self):
        if self.walls is None:
            return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3))
        return self.walls.point, self.walls.normal, self.walls.vel

    def _pairs(self, s, reach):
        point, normal, _ = self._planes()
        pi, pj = close_pairs(s.centre, s.radius, s.box_length, s.periodic, s.offset, reach)
        ws, ww = wall_pairs(s.centre, s.radius, point, normal, reach)
        return Pairs(pi, pj, ws, ww)

    def _bodies(self, s, centre=None):
        return Bodies(s.centre if centre is None else centre, s.radius, s.box_length, s.periodic, s.offset,
                      s.jump)

    # --- lubrication: the split operator ---------------------------------------------------------------
    def split(self, sim, h):
        """Lubrication over h at the current positions, on the free spheres' velocities."""
        s = sim.spheres
        if self.reach_lub <= 0:
            return
        with sim.timers(self.phase):
            self._lub_time += h
            pairs = self._pairs(s, self.reach_lub)
            pi, pj, ws, ww = pairs
            if not (len(pi) or (self.k.lub_walls and len(ws))):
                return
            point, normal, vel = self._planes()
            e, f, g, gap, dv, we, wf, wg, wgap = lubrication_geometry(self._bodies(s), pairs,
                                                                      Planes(point, normal), self.k)
            geo = (pi, pj, e, f, g, dv, ws, we, wf, wg, vel[ww] if len(ww) else np.zeros((0, 3)))
            self.min_gap = min(self.min_gap, gap.min() if len(gap) else np.inf,
                               wgap.min() if len(wgap) else np.inf)
            J = np.zeros((len(pi), 3))
            if self.k.torques:
                self.sweeps = lubrication_solve_spin(
                    s.velocity, s.omega, geo, pair_arms(s.radius, pi, pj, gap), (s.mass, s.inertia, s.radius),
                    s.free, (h, self.tolerance, self.max_sweeps), (J, np.zeros_like(J), np.zeros_like(J)))
            else:
                self.sweeps = lubrication_solve(s.velocity, geo, s.mass, s.free, h, self.tolerance,
                                                self.max_sweeps, J)
            if self._virial:  # r_ij = e (gap + a_i + a_j) across j's nearest image; J the impulse on i over h
                r = e * (gap + s.radius[pi] + s.radius[pj])[:, None]
                self._lub_virial += r.T @ J
            # the drift that follows (this step's, or after the second half the next step's) is 2h long
            self.limited = approach_limit(s.velocity, geo, gap, wgap, s.mass, s.free, self.k, s.radius, 2 * h)

    # --- repulsion: a position force of the spheres' drift ----------------------------------------------
    def substeps(self, sim, dt):
        """Velocity-Verlet sub-steps of the drift: enough to resolve the stiffest repulsion oscillation and
        to move no close pair by more than a tenth of its gap per sub-step."""
        if self.k.rep_force <= 0:
            self._pair_cache = None
            return 1
        s = sim.spheres
        vmax = float(np.abs(s.velocity).max()) if s.n else 0.0
        pairs = self._pair_cache = self._pairs(s, self.reach_rep + 2 * vmax * dt)
        if not (len(pairs.pi) or len(pairs.ws)):
            return 1
        point, normal, _ = self._planes()
        planes = Planes(point, normal)
        omega = repulsion_stiffness(self._bodies(s), pairs, planes, self.k, s.mass)
        gap = repulsion_forces(self._bodies(s), pairs, planes, self.k, self._rep)
        n_omega = dt * omega / SUBSTEP_OMEGA
        n_gap = 2 * vmax * dt / (SUBSTEP_GAP * max(gap, self.k.rep_s_min * float(s.radius.min())))
        self.substeps_last = int(min(MAX_SUBSTEPS, max(1, math.ceil(max(n_omega, n_gap)))))
        return self.substeps_last

    def position_forces(self, sim, centre, out):
        """Repulsion on each sphere at the sub-step positions ``centre`` into out (n, 3)."""
        if self._pair_cache is None:
            out[:, :] = 0.0
            return
        s = sim.spheres
        point, normal, _ = self._planes()
        gap = repulsion_forces(self._bodies(s, centre), self._pair_cache, Planes(point, normal), self.k, out)
        self.min_gap = min(self.min_gap, gap)

    # --- the contact share of the stress (`Simulation.stress`) --------------------------------------------
    def virial_state(self):
        """The lubrication average under way (`take_virial`'s sums), JSON-ready: a point run in pieces saves
        it, so that its next sample averages over the same steps as a run in one go."""
        return {"virial": [float(v) for v in np.ravel(self._lub_virial)], "time": float(self._lub_time)}

    def restore_virial(self, state):
        """Take back a `virial_state`."""
        self._lub_virial = np.asarray(state["virial"], dtype=np.float64).reshape(3, 3)
        self._lub_time = float(state["time"])

    def take_virial(self, sim):
        """(lubrication, repulsion) sums of r_ij (x) F_ij over the sphere pairs, each 3x3: the lubrication
        impulses of the splits since the last call divided by their time (a time average: its forces are
        impulses, not a state function), the repulsion at the current positions. Sphere-wall pairs are
        left out (there are no walls under Lees-Edwards shear, the only scenes that ask for a stress)."""
        lub = self._lub_virial / self._lub_time if self._lub_time > 0 else np.zeros((3, 3))
        self._lub_virial = np.zeros((3, 3))
        self._lub_time = 0.0
        rep = np.zeros((3, 3))
        if self.k.rep_force > 0:
            s = sim.spheres
            repulsion_virial(self._bodies(s), self._pairs(s, self.reach_rep), self.k, rep)
        return lub, rep
