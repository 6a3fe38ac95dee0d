"""A running simulation: scene -> particles -> repeated steps, on the ranks of one communicator.

The parts, each in its own module: the particle fields and their roles (`state`), the coefficients the
scene derives (`model.Coefficients`), the terms of the step (`terms`: fluid pairs, boundary pairs,
rigid-body coupling, ...), and the integrator (`integrator.VelocityVerlet`, the modified velocity Verlet
of physics.md 7.1, over the fluid and the rigid bodies). All parallel work goes through `decomposition`:
migrate, ghost halo and reductions.
"""

import numba
import numpy as np

from decomposition import Decomposition, Halo, LeesEdwards, imbalance, migrate

from ..bodies.spheres import SphereGroup, SphereSet
from ..physics.density import number_density, polymer_stress_factors, pressure_factors
from ..physics.rates import Factors, FinishCoef, finish_rates, solid_forces
from ..run import smoke
from ..terms import build_terms
from ..terms.work import PairWork
from . import lattice, state, timestep
from .integrator import FluidGroup, VelocityVerlet
from .model import Coefficients
from .neighbours import CellGrid
from .pair_rule import OncePairs
from .scratch import Scratch
from .timers import PhaseTimers
from .timestep import scene_timestep

#: Steps between re-sorts of the owned particles into cell order (particles move << dx per step).
RESORT_EVERY = 20


class Simulation:
    """Owns the decomposition, this rank's particles (``p``), the step's terms and integrator, the clock."""

    def __init__(self, scene, comm, particles=None):
        self.scene = scene
        self.coef = coef = Coefficients.from_scene(scene)
        lo, hi = lattice.global_box(scene)
        shear = LeesEdwards(scene.shear.rate, flow=0, gradient=2) if scene.shear is not None else None
        self.decomp = Decomposition(comm, lo, hi, scene.periodic, ghost_width=coef.r_cut,
                                    layout=scene.domain.layout, dims=scene.domain.dims, shear=shear)
        self.timestep = scene_timestep(scene)  # the dt and steps `sphve plan` states
        self.dt = self.timestep.dt
        self._set_grid()
        self.timers = PhaseTimers()
        self.scratch = Scratch()  # pair-pass work arrays kept between steps
        self.threads = numba.get_num_threads()  # private accumulators per thread in the pair kernels
        if particles is None:
            particles = lattice.build_particles(scene, self.decomp.sub_lo, self.decomp.sub_hi)
        self.p = state.complete(particles, coef.polymer)
        self.spheres = None
        self.boundaries = bool(scene.walls) or bool(scene.spheres)  # any fluid-boundary pairs
        self.terms = build_terms(scene, coef)
        reflect = scene.fluid.exclusion == "reflect"
        walled = ~np.asarray(scene.periodic)
        fluid_walls = ((np.zeros(3), np.asarray(scene.domain.size, dtype=np.float64), walled)
                       if reflect and walled.any() else None)
        groups = [FluidGroup(coef.polymer, fluid_walls)]
        if scene.spheres:
            self.spheres = SphereSet(scene, lo, hi - lo, lattice.n_lattice_sites(scene), self.decomp.shear)
            groups.append(SphereGroup(self.spheres, [t for t in self.terms if hasattr(t, "position_forces")],
                                      exclusion=reflect))
        self.pair_terms = [t for t in self.terms if hasattr(t, "pairs")]
        self.body_terms = [t for t in self.terms if hasattr(t, "bodies")]
        self.integrator = VelocityVerlet(groups, [t for t in self.terms if hasattr(t, "split")])
        self.t = 0.0
        self.step_count = 0
        self.first_step = 0  # the step this process began at (a restart: the checkpoint's; `smoke`)
        self.max_accel = 0.0
        self.wall_force_local = np.zeros((2 * len(scene.walls), 3))
        self._have_rates = False

    # --- what the scene derived (see model.Coefficients) ---------------------------------------------
    @property
    def mass(self):
        return self.coef.mass

    @property
    def dx(self):
        return self.coef.dx

    @property
    def r_cut(self):
        return self.coef.r_cut

    @property
    def polymer(self):
        return self.coef.polymer

    @property
    def body_force(self):
        return self.coef.body_force

    @property
    def n_owned(self):
        """Number of particles this rank owns."""
        return len(self.p["x"])

    def n_total(self):
        """Number of particles on all ranks (a collective call)."""
        return self.decomp.sum_int(self.n_owned)

    def n_of_kinds(self):
        """Particles of each kind on all ranks, {"fluid": n, "wall": n, "sphere": n} (a collective call)."""
        kinds = sorted(state.KIND_NAMES)
        local = np.array([np.count_nonzero(self.p["kind"][:self.n_owned] == k) for k in kinds], dtype=float)
        return {state.KIND_NAMES[k]: int(v) for k, v in zip(kinds, self.decomp.sum(local), strict=True)}

    @property
    def have_rates(self):
        """Whether the rates of the present state are evaluated (a checkpoint records it)."""
        return self._have_rates

    def set_rows(self, rows, with_rates=False):
        """Replace this rank's particle rows (a tool that traces or trims them: `run.bench`'s memory count,
        `validation.angular`'s blob); unless they carry the present rates (``with_rates``: copies of the
        rows), the rates are evaluated again at the next step."""
        self.p = rows
        self._have_rates = self._have_rates and with_rates

    def fluid_mask(self):
        """Boolean mask of this rank's fluid particles."""
        return self.p["kind"] == state.FLUID

    @classmethod
    def from_checkpoint(cls, path, scene, comm):
        """The simulation saved in checkpoint ``path`` (written by `io.checkpoint.write_checkpoint`) on
        ``comm``. On the same rank count and process grid it continues bit-identically (rows, their order,
        the rates of the last evaluation); on another the rows, rates included, are migrated first."""
        from ..io.checkpoint import read_header, read_state

        head = read_header(path)
        sim = cls(scene, comm, particles={"x": np.zeros((0, 3))})  # no lattice: the rows come from the file
        rows, spheres, same = read_state(path, sim.decomp)  # same layout: the edges it was written with
        sim._set_grid()
        sim.p = rows
        sim.t, sim.step_count, sim.dt = float(head["time"]), int(head["step"]), float(head["dt"])
        sim.first_step = sim.step_count
        sim.decomp.set_time(sim.t)
        if sim.spheres is not None:
            sim.spheres.set_time(sim.t)
        sim.max_accel = float(head["max_accel"])
        if sim.spheres is not None:
            for name, value in spheres.items():
                getattr(sim.spheres, name)[...] = value
        if not same:  # another layout: every row (with its rates) to the rank that owns it now
            sim.p = migrate(sim.decomp, rows)
        for g in sim.integrator.groups:
            g.refresh(sim)
        # the rates of the last evaluation (at the predicted state inside the last step) travel with the
        # rows: recomputing them at the saved, fully kicked state would give different ones
        sim._have_rates = bool(head.get("have_rates", True))
        return sim

    # --- the layout ------------------------------------------------------------------------------------
    def set_edges(self, edges):
        """Move the subdomain edges (`Decomposition.set_edges`) and every row, with its rates, to its new
        owner; the cell grid follows the new subdomain. Collective."""
        self.decomp.set_edges(edges)
        self._relayout()

    def rebalance(self, by="count", relax=1.0, threshold=1.0, busy_seconds=None):
        """Even out the rank loads (`Decomposition.balance`) if their max/mean exceeds ``threshold``:
        ``by = "count"`` weighs every row 1, ``"time"`` shares ``busy_seconds`` (this rank's compute time
        since the last balance) over its rows. Returns (max/mean load before, moved). Collective."""
        n = self.n_owned
        if by == "time":
            weight = np.full(n, (busy_seconds or 0.0) / max(n, 1))
        else:
            weight = np.ones(n)
        before = imbalance(self.decomp.loads(weight))
        if before <= threshold:
            return before, False
        with self.timers("load balance"):
            self.decomp.balance(self.p["x"], weight, relax)
            self._relayout()
        return before, True

    def _set_grid(self):
        """The cell grid around this rank's subdomain and, where the ranks' grids form one global grid, the
        owned-ghost pair rule (`pair_rule`; ``once`` None otherwise). Rebuilt whenever the edges move;
        collective."""
        self.grid = CellGrid.around(self.decomp.sub_lo, self.decomp.sub_hi, self.coef.r_cut)
        self.once = OncePairs.for_grid(self.decomp, self.grid)

    def ghosts(self, arrays, kinds):
        """The halo of the owned positions, the given owned fields extended by their ghost rows, and where
        the rows go in the cells under the owned-ghost rule (`pair_rule.OncePairs.place`; else None): one
        exchange for all."""
        halo = Halo(self.decomp, self.p["x"])
        arrays, kinds = list(arrays), list(kinds)
        if self.once is not None:
            arrays.append(self.once.centres(self.p["x"]))
            kinds.append("position")  # the centres cross periodic faces with the positions' whole-box shift
        outs = halo.get_many(arrays, kinds)
        place = self.once.place(halo.x, outs.pop()) if self.once is not None else None
        return halo, outs, place

    def columns(self, halo, place):
        """The cell columns of the halo's rows (`neighbours.CellGrid.columns`) placed by ``place``."""
        return self.grid.columns(halo.x, self.n_owned, place)

    def _relayout(self):
        """After the edges moved: the rows (rates included) to their owners, the cell grid, the groups."""
        self.p = migrate(self.decomp, self.p)
        self._set_grid()
        for g in self.integrator.groups:
            g.refresh(self)

    # --- the step -------------------------------------------------------------------------------------
    def initialise(self):
        """First rate evaluation; with an automatic dt, tighten dt if the initial accelerations demand it."""
        self.evaluate_rates()
        if self.scene.time.dt == 0 and self.acceleration_limit() < self.dt:
            self.timestep = scene_timestep(self.scene, max_accel=self.max_accel)
            self.dt = self.timestep.dt

    def step(self):
        """Advance one time step (the integrator's modified velocity Verlet, physics.md 7.1)."""
        smoke.check(self)  # a smoke run (SPHVE_SMOKE) stops here after its steps
        if not self._have_rates:
            self.evaluate_rates()
        self.integrator.step(self, self.dt)

    def set_dt(self, dt):
        """Take steps of ``dt`` from now on (the time-step control's choice; a study's forced step)."""
        if not dt > 0:
            raise ValueError(f"time step {dt!r}: must be > 0")
        self.dt = float(dt)

    def dt_binding(self):
        """The limit that sets the present dt: the scene's binding limit (`timestep.scene_timestep`), or
        "acceleration" once the run's time-step control has shrunk dt below it."""
        if self.scene.time.dt == 0 and self.dt < self.timestep.dt * (1 - 1e-9):
            return "acceleration"
        return self.timestep.binding

    def advance_clock(self, dt):
        """The integrator's drift has moved everything by dt."""
        self.t += dt
        self.step_count += 1

    def reverse_shear(self):
        """Reverse the Lees-Edwards shear now (rate -> -rate, the image offset continuous) and every velocity
        and spin with it, then the rates: the time reversal of Stokes flow, which a Newtonian pair must
        retrace (the pair-le-newtonian reversal test). Collective."""
        if self.decomp.shear is None:
            raise ValueError("reverse_shear: this scene has no Lees-Edwards shear")
        sh = self.decomp.shear.reversed(self.decomp.length, self.t)
        self.decomp.shear = sh
        if self.spheres is not None:
            self.spheres.shear = sh
            self.spheres.velocity *= -1.0
            self.spheres.omega *= -1.0
        self.p["v"] *= -1.0
        self.evaluate_rates()

    def evaluate_rates(self):
        """Rates at the current state: migrate, ghosts and density, then every term, then the sums."""
        self._migrate()
        work = self._density_pass()
        work.schedule(self.pair_terms)
        for term in self.pair_terms:
            with self.timers(term.phase):
                term.pairs(self, work)
        solid_force = self._finish(work)
        del work
        for term in self.body_terms:
            term.bodies(self, solid_force)
        with self.timers("reductions"):
            local = max((g.max_acceleration(self) for g in self.integrator.groups), default=0.0)
            self.max_accel = self.decomp.max(local)
        self._have_rates = True

    def stress(self):
        """The system's stress tensor sigma = -P at the current state (collective): {"kinetic", "pressure",
        "viscous", "polymer", "lubrication", "repulsion", "total"}, each 3x3, summed over the ranks and
        divided by the box volume (`physics.stress`): the fluid-fluid pairs, the fluid-sphere pairs with
        their lever from the sphere's centre (in the pressure, viscous and polymer parts), the sphere pairs'
        lubrication (averaged over the steps since the last call) and repulsion, and the kinetic parts of
        fluid and spheres. Wall pairs are not counted. Uses the densities of the last rate evaluation. Two
        more entries split the total a second way: "stresslet", the fluid-sphere pairs' share of the
        pressure, viscous and polymer parts (the fluid's traction on the spheres with its lever from their
        centres, less the mean fluid pressure's exact share), and "particle", the stresslet plus lubrication
        and repulsion: the particle phase's stress, -trace/3 of it the particle pressure."""
        from ..physics.boundary import BoundaryCells, Rows
        from ..physics.rates import FluidInputs, sorted_inputs
        from ..physics.stress import PARTS, boundary_virial, kinetic, pair_virial, sphere_kinetic

        self.decomp.set_time(self.t)
        p, coef, n = self.p, self.coef, self.n_owned
        fluid = p["kind"] == state.FLUID
        halo, (v_ext, d_ext), place = self.ghosts([p["v"], p["d"]], ["velocity", "scalar"])
        cols = self.columns(halo, place)
        fac = Factors(*pressure_factors(d_ext, coef.mass, coef.c_s2, coef.rho0))
        taud2 = None
        if coef.polymer:
            taud2 = polymer_stress_factors(halo.get(p["c"]), fac.inv_d, coef.modulus)
        keep = np.ones(len(cols.perm), bool)
        if self.boundaries:
            kinds = halo.get(p["kind"])
            keep = kinds[cols.perm] == state.FLUID
        fcols = cols.select(keep)
        nf = len(fcols.perm)
        S = np.empty((6, nf)) if coef.polymer else None
        gathered = np.empty((6, nf))
        sorted_inputs(fcols.perm, v_ext, fac, taud2, gathered, S)
        out = np.zeros((self.threads, 3, 9))
        mvisc = coef.pair.eta_s if coef.fluid_morris else None
        both = fcols.both if fcols.both is not None else np.zeros(0, np.bool_)
        pair_virial(fcols.table, fcols.pos, fcols.perm, n, both, FluidInputs(*gathered), S, coef.pair, mvisc,
                    out)
        virial = out.sum(axis=0)
        fb = np.zeros((3, 9))
        rate = self.scene.shear.rate if self.scene.shear is not None else 0.0
        z_mid = 0.5 * self.scene.domain.size[2]
        if self.spheres is not None:  # the fluid-sphere pairs, lever from the centre image
            bcols = cols.select(~keep)
            cells = BoundaryCells(fcols.start, fcols.perm, bcols.start, bcols.perm, self.grid.ncell,
                                  self.grid.k, n, bcols.table.box, bcols.zs)
            rows = Rows(halo.x, v_ext, kinds, halo.get(p["body"]))
            # the mean fluid pressure: its share of the fluid-sphere pairs is the exact p_ref V_s I
            own = fluid[:n]
            pres = fac.pd2[:n][own] / (fac.inv_d[:n][own] ** 2)
            p_ref = self.decomp.sum(np.array([pres.sum(), float(own.sum())]))
            p_ref = float(p_ref[0] / max(p_ref[1], 1.0))
            boundary_virial(cells, rows, fac, taud2, coef.pair, self.spheres.table(), p_ref, fb)
            virial += fb
        kin = kinetic(p["x"][:n], p["v"][:n], fluid[:n], coef.mass, rate, z_mid)
        local = np.concatenate([kin.ravel(), virial.ravel(), fb.sum(axis=0)])
        volume = float(np.prod(self.decomp.length))
        total = self.decomp.sum(local) / volume
        parts = {"kinetic": -total[:9].reshape(3, 3)}
        for k, name in enumerate(PARTS):
            parts[name] = -total[9 * (k + 1):9 * (k + 2)].reshape(3, 3)
        end = 9 * (len(PARTS) + 1)
        stresslet = -total[end:end + 9].reshape(3, 3)
        # the sphere state is replicated on every rank: its shares are added after the sum, once
        lub = rep = np.zeros((3, 3))
        if self.spheres is not None:
            parts["kinetic"] = parts["kinetic"] - sphere_kinetic(self.spheres, rate, z_mid) / volume
            solid = sum(sp.volume for sp in self.scene.spheres)
            parts["pressure"] = parts["pressure"] - p_ref * solid / volume * np.eye(3)
            short = [t for t in self.terms if hasattr(t, "take_virial")]
            if short:
                lub, rep = short[0].take_virial(self)
        parts["lubrication"] = -lub / volume
        parts["repulsion"] = -rep / volume
        parts["total"] = sum(parts[k] for k in ("kinetic",) + PARTS + ("lubrication", "repulsion"))
        parts["stresslet"] = stresslet  # views of the parts above, not added to the total again
        parts["particle"] = stresslet + parts["lubrication"] + parts["repulsion"]
        return parts

    def acceleration_limit(self):
        """time.acceleration_factor 0.25 sqrt(h / max|a|) for the accelerations of the last rate evaluation
        (physics.md 7.2; `timestep.acceleration_limit`)."""
        return timestep.acceleration_limit(self.coef.h, self.max_accel, self.scene.time.acceleration_factor)

    # --- the parts of a rate evaluation ---------------------------------------------------------------
    def _migrate(self):
        """Move particles to their owners (rates are recomputed: dropped, not moved); re-sort periodically."""
        p = state.without_rates(self.p, self.polymer)
        self.p = None  # the migration may copy the state: let the old arrays go meanwhile
        self.decomp.set_time(self.t)  # the Lees-Edwards offset of this state (no-op without shear)
        if self.spheres is not None:
            self.spheres.set_time(self.t)
        with self.timers("migration"):
            p = migrate(self.decomp, p, copy=False, velocity_key="v")  # nothing else holds these arrays
        if self.step_count % RESORT_EVERY == 0:
            with self.timers("cell sort"):
                # cell-ordered storage: neighbours are then close in memory in every pair pass
                order = np.argsort(self.grid.cell_index(p["x"]), kind="stable")
                p = {k: a[order] for k, a in p.items()}
        self.p = p
        for g in self.integrator.groups:
            g.refresh(self)

    def _density_pass(self):
        """Ghosts, cell columns and the summation density (Eq. 2); the stress factors (Eq. 3-4, 6)."""
        p, coef = self.p, self.coef
        n = self.n_owned
        with self.timers("ghost exchange"):
            names, kinds = zip(*state.ghost_fields(coef.polymer), strict=True)
            halo, ext, place = self.ghosts([p[k] for k in names], kinds)
            rows = dict(zip(names, ext, strict=True))
        with self.timers("neighbour search"):
            cols = self.columns(halo, place)
        with self.timers("density"):
            part = self.scratch.array("density", (self.threads, len(cols.xs)))  # per-thread sums
            number_density(cols.pos, cols.table, coef.kernel, part)
            if cols.table.once:  # the ghosts' shares of the pairs evaluated here, summed at their owners
                d = np.empty(halo.n_total)
                d[cols.perm] = part[0]
                if cols.both is not None:
                    d[cols.both] = 0.0  # pairs their owners evaluate themselves
                with self.timers("ghost exchange"):
                    p["d"] = halo.put(d, copy=False).copy()
                del d
            else:
                p["d"] = cols.unsort(part[0])
            del part
        with self.timers("ghost exchange"):
            d_ext = halo.get(p["d"])
        with self.timers("forces"):
            fac = Factors(*pressure_factors(d_ext, coef.mass, coef.c_s2, coef.rho0))
            del d_ext
            taud2 = polymer_stress_factors(rows["c"], fac.inv_d, coef.modulus) if coef.polymer else None
        fcols, bcols = cols, None
        if self.boundaries:  # fluid-fluid pairs among the fluid only, boundary pairs in their own term
            with self.timers("neighbour search"):
                fluid = rows["kind"][cols.perm] == state.FLUID
                bcols, fcols = cols.select(~fluid), cols.select(fluid)
        del cols
        # the pair sums are allocated by the first term that adds to them (after it has released what it
        # no longer needs: a lower memory peak than allocating them here)
        shape = (self.threads, 12 if coef.polymer else 3, len(fcols.perm))
        return PairWork(halo=halo, rows=rows, fcols=fcols, bcols=bcols, fac=fac, taud2=taud2, sums=None,
                        sums_shape=shape, scratch=self.scratch, sf=np.zeros((self.threads, 0, 6)),
                        wf=np.zeros((self.threads, 0, 3)), n=n,
                        reverse=(halo.reverse(), fcols.both) if fcols.table.once else None)

    def _finish(self, work):
        """Acceleration and dc/dt of the owned fluid from the pair sums; the SPH force on each owned
        sphere particle (no rows without spheres)."""
        p, coef, n = self.p, self.coef, work.n
        with self.timers("forces"):
            acc = np.zeros((n, 3))
            cdot = np.zeros((n, 6 if coef.polymer else 0))
            fin = FinishCoef(1.0 / coef.mass, coef.body_force, coef.inv_lam)
            finish_rates(work.sums, work.fcols.perm, n, fin, p.get("c"), acc, cdot)
            solid_force = np.zeros((n if self.spheres is not None else 0, 6))
            if self.spheres is not None:
                solid_forces(work.sf, work.bcols.perm, n, p["kind"], solid_force)
        p["a"] = acc
        if coef.polymer:
            p["cdot"] = cdot
        # this rank's share of the force on each wall plane (summed over ranks by the writer that asks)
        self.wall_force_local = work.wf.sum(axis=0) if work.wf.shape[1] else np.zeros((0, 3))
        return solid_force
