"""A running simulation: scene -> particles -> repeated steps, on the ranks of one communicator.

The step is the modified velocity Verlet of Groot & Warren with lambda = 1/2 (physics.md 7.1):
  v~ = v + dt/2 a,  c~ = c + dt/2 cdot,  r += dt v~,  [rates at (r, v~, c~)],  v = v~ + dt/2 a,
  c = c~ + dt/2 cdot.
All parallel work goes through `decomposition`: migrate, ghost halo (get) and reductions.
"""

import numba
import numpy as np

from decomposition import Decomposition, Halo, migrate

from . import lattice
from .bodies.spheres import SphereSet
from .integrate import advance
from .kernel import kernel_constants
from .neighbours import CellGrid
from .physics.density import number_density, polymer_stress_factors, pressure_factors
from .physics.rates import DIM, boundary_pairs, check_buffer, finish_rates, fluid_pairs, sorted_inputs
from .scratch import Scratch
from .timers import PhaseTimers
from .timestep import choose_dt

#: Per-particle outputs of `evaluate_rates`, never migrated (recomputed after every migration).
RATE_FIELDS = ("a", "d", "cdot")

#: Steps between re-sorts of the owned particles into cell order (particles move << dx per step).
RESORT_EVERY = 20


class Simulation:
    """Owns the decomposition, the particle arrays of this rank and the clock."""

    def __init__(self, scene, comm):
        self.scene = scene
        dom, fl = scene.domain, scene.fluid
        self.dx = dom.dx
        self.r_cut = dom.r_cut * dom.dx
        self.h, self.hinv, self.w_norm, self.dw_norm = kernel_constants(self.r_cut)
        self.mass = fl.rho * dom.dx**3
        self.polymer = fl.polymer
        self.modulus = fl.eta_p / fl.relaxation_time if fl.polymer else 0.0
        self.inv_lam = 1.0 / fl.relaxation_time if fl.polymer else 0.0
        self.body_force = np.asarray(fl.body_force, dtype=np.float64)
        lo, hi = lattice.global_box(scene)
        self.decomp = Decomposition(comm, lo, hi, scene.periodic, ghost_width=self.r_cut,
                                    layout=dom.layout, dims=dom.dims)
        self.wall_point, self.wall_normal, self.wall_vel = lattice.wall_table(scene)
        self.ratio_cap = scene.walls.ratio_cap if scene.walls else 0.5
        self.wall_floor = scene.walls.d_floor * dom.dx if scene.walls else 0.0  # floor on d_A
        self.wall_speed = 0.0 if self.wall_vel is None else float(np.abs(self.wall_vel).max())
        for sp in scene.spheres:  # the sound limit uses the fastest solid surface
            surface = np.linalg.norm(sp.velocity) + np.linalg.norm(sp.omega) * sp.radius
            self.wall_speed = max(self.wall_speed, float(surface))
        self.timestep = choose_dt(scene, max_speed=self.wall_speed)
        self.dt = self.timestep.dt
        self.grid = CellGrid.around(self.decomp.sub_lo, self.decomp.sub_hi, self.r_cut)
        self.timers = PhaseTimers()
        self.scratch = Scratch()  # pair-pass work arrays kept between steps
        self.threads = numba.get_num_threads()  # private accumulators per thread in the pair kernels
        p = lattice.build_particles(scene, self.decomp.sub_lo, self.decomp.sub_hi)
        n = len(p["x"])
        p["a"] = np.zeros((n, 3))
        p["d"] = np.zeros(n)
        if self.polymer:
            p["c"] = np.tile(np.array([1.0, 0.0, 0.0, 1.0, 0.0, 1.0]), (n, 1))
            p["cdot"] = np.zeros((n, 6))
        self.p = p
        lo, hi = lattice.global_box(scene)
        self.spheres = None
        if scene.spheres:
            self.spheres = SphereSet(scene, lo, hi - lo, lattice.n_lattice_sites(scene))
        self.t = 0.0
        self.step_count = 0
        self.max_accel = 0.0
        self._have_rates = False

    @property
    def n_owned(self):
        """Number of particles this rank owns."""
        return len(self.p["x"])

    def n_total(self):
        """Number of particles on all ranks (a collective call)."""
        return self.decomp.sum_int(self.n_owned)

    def evaluate_rates(self):
        """Migrate, build ghosts and cells, then density and the fused force/conformation pass."""
        # the rates are recomputed below: drop them now instead of migrating them
        p = self.p = {k: a for k, a in self.p.items() if k not in RATE_FIELDS}
        with self.timers("migration"):
            p = migrate(self.decomp, p)
        if self.step_count % RESORT_EVERY == 0:
            with self.timers("cell sort"):
                # cell-ordered storage: neighbours are then close in memory in every pair pass
                order = np.argsort(self.grid.cell_index(p["x"]), kind="stable")
                p = {k: a[order] for k, a in p.items()}
        self.p = p
        n = len(p["x"])
        with self.timers("ghost exchange"):
            halo = Halo(self.decomp, p["x"])
            fields = [p["v"], p["kind"], p["body"]] + ([p["c"]] if self.polymer else [])
            kinds = ["velocity", "scalar", "scalar"] + (["scalar"] if self.polymer else [])
            ext = halo.get_many(fields, kinds)  # one message per halo stage for all fields
        with self.timers("neighbour search"):
            cols = self.grid.columns(halo.x, n)
        with self.timers("density"):
            part = self.scratch.array("density", (self.threads, len(cols.xs)))  # per-thread sums
            number_density(cols.xs, cols.ys, cols.zs, cols.table, self.r_cut, self.hinv, self.w_norm, part)
            d = cols.unsort(part[0])
            del part
        with self.timers("ghost exchange"):
            work = [halo, ext, halo.get(d), cols]
        del cols, halo, ext  # _pair_rates holds the only references, so it can free them as it goes
        acc, cdot, solid_force = self._pair_rates(work)
        p["a"] = acc
        p["d"] = d
        if self.polymer:
            p["cdot"] = cdot
        self._have_rates = True
        if self.spheres is not None:
            with self.timers("rigid bodies"):
                # owned sphere particles: valid until the next migration (used again by step())
                self._sphere_rows = np.nonzero(p["kind"] == lattice.SPHERE)[0]
                local = self.spheres.local_force_torque(p["x"], solid_force, p["body"], self._sphere_rows)
            with self.timers("reductions"):
                self.spheres.set_force_torque(self.decomp.sum(local))  # one Allreduce for all spheres
        with self.timers("reductions"):
            a2 = np.einsum("ij,ij->i", acc, acc)
            self.max_accel = np.sqrt(self.decomp.max(float(a2.max()) if n else 0.0))
        if self.spheres is not None:
            self.max_accel = max(self.max_accel, self.spheres.max_acceleration())

    def _pair_rates(self, work):
        """Accelerations, dc/dt and sphere-particle forces from the pair passes (Eq. 1, 5-7).

        Consumes ``work`` = [halo, ghost-extended fields, extended d, density columns]: arrays are
        dropped as soon as they are no longer needed (without boundaries, the unsorted extended
        arrays as soon as their sorted copies exist), so the pair pass's memory peak is low.
        """
        halo, ext, d_ext, cols = work
        work.clear()
        p, n, fl = self.p, self.n_owned, self.scene.fluid
        boundary = self.wall_point is not None or self.spheres is not None
        with self.timers("forces"):
            pd2, inv_d = pressure_factors(d_ext, self.mass, fl.c_s**2, fl.rho0)
            del d_ext
            taud2 = polymer_stress_factors(ext[3], inv_d, self.modulus) if self.polymer else None
            if boundary:  # fluid-fluid pairs among the fluid only; boundary pairs in their own pass
                with self.timers("neighbour search"):
                    fluid = ext[1][cols.perm] == lattice.FLUID
                    bcols, cols = cols.select(~fluid), cols.select(fluid)
                    del fluid
            perm = cols.perm
            check_buffer(cols.table)
            nf = len(perm)
            sc = self.scratch
            S = sc.array("S", (6, nf)) if self.polymer else None
            ins = [sc.array(f"in{m}", nf) for m in range(6)]  # u, v, w, P/d^2, 1/d^2, 1/d
            sorted_inputs(perm, ext[0], pd2, inv_d, taud2, *ins, S)
            if not boundary:
                pd2 = inv_d = taud2 = halo = None
                ext.clear()
            # Eq. 1's viscous term: Hu-Adams (D+2) eta_s (e.v)/r W' e, or Morris's eta_s v W'/r as an option
            visc = (DIM + 2.0) * fl.eta_s
            mvisc = fl.eta_s if fl.viscous_form == "morris" else None
            bmvisc = fl.eta_s if fl.boundary_viscous_form == "morris" else None  # fluid-boundary pairs
            sums = sc.array("sums", (self.threads, 12 if self.polymer else 3, nf))  # per-thread pair sums
            fluid_pairs(cols.table, cols.xs, cols.ys, cols.zs, *ins, S, self.r_cut, self.hinv, self.dw_norm,
                        visc, mvisc, sums)
            del S, ins
            bperm = np.zeros(0, np.int64)
            sf = np.zeros((self.threads, 0, 3))
            if boundary:
                with self.timers("boundary pairs"):  # absent from a periodic box's phases
                    v, kind, body = ext[:3]
                    c = ext[3] if self.polymer else None
                    bperm = bcols.perm
                    nb = len(bperm) if self.spheres is not None else 0
                    sf = self.scratch.array("sf", (self.threads, nb, 3))
                    g = self.grid
                    boundary_pairs(sums, sf, cols.start, perm, bcols.start, bperm, g.ncell, g.k, n, halo.x, v,
                                   kind, body, pd2, inv_d, taud2, c, self.r_cut, self.hinv, self.dw_norm,
                                   visc, bmvisc, fl.boundary_gradient == "full", self.wall_point,
                                   self.wall_normal, self.wall_vel,
                                   self.ratio_cap, self.wall_floor, self._sphere_table())
            acc = np.zeros((n, 3))
            cdot = np.zeros((n, 6 if self.polymer else 0))
            solid_force = np.zeros((n if self.spheres is not None else 0, 3))
            finish_rates(sums, perm, n, 1.0 / self.mass, self.body_force, p.get("c"), self.inv_lam, sf, bperm,
                         p["kind"], acc, cdot, solid_force)
            return acc, cdot, solid_force

    def _sphere_table(self):
        """None without spheres, else the tuple of sphere arrays the boundary pass reads (boundary_pairs)."""
        s = self.spheres
        if s is None:
            return None
        return (s.centre, s.radius, s.velocity, s.omega, s.cap, s.surface_point, s.box_length, s.periodic,
                s.floor)

    def acceleration_limit(self):
        """0.25 sqrt(h / max|a|) for the accelerations of the last rate evaluation (physics.md 7.2)."""
        return 0.25 * np.sqrt(self.h / self.max_accel) if self.max_accel > 0 else np.inf

    def initialise(self):
        """First rate evaluation; with an automatic dt, tighten dt if the initial accelerations demand it."""
        self.evaluate_rates()
        if self.scene.time.dt == 0 and self.acceleration_limit() < self.dt:
            self.timestep = choose_dt(self.scene, max_speed=self.wall_speed, max_accel=self.max_accel)
            self.dt = self.timestep.dt

    def step(self):
        """Advance one time step (modified velocity Verlet, physics.md 7.1)."""
        if not self._have_rates:
            self.evaluate_rates()
        p, dt, sph = self.p, self.dt, self.spheres
        with self.timers("integrate"):
            advance(p["v"], 0.5 * dt, p["a"])
            if self.polymer:
                advance(p["c"], 0.5 * dt, p["cdot"])
            advance(p["x"], dt, p["v"])
        if sph is not None:
            with self.timers("rigid bodies"):
                # the bodies take the same split: half kick, drift, place their particles (predicted V, Omega)
                sph.kick(0.5 * dt)
                sph.drift(dt)
                sph.place(p["x"], p["v"], p["body"], p["gid"], self._sphere_rows)
        self.t += dt
        self.step_count += 1
        del p  # the migration in evaluate_rates copies the state; let the old arrays go meanwhile
        self.evaluate_rates()
        p = self.p
        with self.timers("integrate"):
            advance(p["v"], 0.5 * dt, p["a"])
            if self.polymer:
                advance(p["c"], 0.5 * dt, p["cdot"])
        if sph is not None:
            with self.timers("rigid bodies"):
                sph.kick(0.5 * dt)
                sph.set_velocities(p["x"], p["v"], p["body"], self._sphere_rows)

    def fluid_mask(self):
        """Boolean mask of this rank's fluid particles."""
        return self.p["kind"] == lattice.FLUID
