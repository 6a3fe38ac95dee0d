"""A rheometer: a phi x Wi grid of Lees-Edwards suspensions, several seeds, each point beside a matrix-only
run of the same fluid, box and lattice (`sphve rheology`, issue 33).

Lengths are in sphere radii a, times in 1/rate: the box is ``box_a`` a on a side, dx = a / ``a_dx``, the
particle Reynolds number Re_a = rho rate a^2 / eta sets eta, and c_s gives Ma = rate L / (2 c_s) = MACH. The
fluid is Newtonian for Wi = 0, else Oldroyd-B with ``beta`` and lambda = Wi / rate. Each run averages the
stress tensor (`Simulation.stress`, by parts) over a strain window after a start-up, with the standard error
of 5 block averages. One row per run, appended to a JSON-lines file as soon as the run ends: a rerun of the
same command skips the points whose rows are there (restartable at point granularity; a smoke run's rows,
``"result": "smoke"``, are run again).

Conventions: 1 = flow (x), 2 = gradient (z), 3 = vorticity (y): Sigma_11 = sigma_xx, Sigma_22 = sigma_zz,
Sigma_33 = sigma_yy, N1 = Sigma_11 - Sigma_22, N2 = Sigma_22 - Sigma_33. A suspension row divides by its
matrix row's sigma_zx (eta_r, N1/(eta_m rate), N2/(eta_m rate)) and keeps every part of
`Simulation.stress` (`suspension_cases.sample_stress`).
The particle pressure is -trace/3 of the "particle" part (the fluid-sphere pairs' stresslet plus
lubrication and repulsion) less its value at t = 0 (``particle_pressure_rest``): the fluid next to the
shells can sit off the mean pressure (0.26 p_0 phi for a sphere on an unjittered lattice after one
evaluation, tests/unit/test_lees_edwards.py), an offset that the flow's own particle pressure, O(eta rate)
at phi 0.3, would not stand out of. The pair statistics of the spheres over the window
(`PairStatistics`): g(r) and, in the shear plane, the angular distribution of the near pairs.
"""

import json
import os
import time
from dataclasses import asdict, dataclass

import numpy as np

from ..analysis.statistics import block_average
from ..core.simulation import Simulation
from ..scene import load_scene
from .suspension_cases import BLOCKS, sample_stress

#: The sphere radius of every point (the built-in suspension-rheology scene's), the Mach number, rho.
RADIUS = 0.0625
MACH = 0.025
RHO = 1.0
#: Strain between stress samples.
SAMPLE = 0.02
#: g(r): centre distances r/a in [2, GR_MAX) in GR_BINS bins; near pairs (r/a < NEAR) in the shear plane
#: (|dy| < a) by their angle in the x-z plane, atan2(dz, dx) folded into [0, pi), in ANGLE_BINS bins.
GR_MAX, GR_BINS, NEAR, ANGLE_BINS = 4.0, 40, 2.5, 18


class PairStatistics:
    """Sphere pair counts over the samples of a window (centres replicated on every rank: no communication),
    minimum image with the Lees-Edwards offset: g(r) and the shear-plane angles of the near pairs; and the
    spheres' mean spin about the vorticity axis y (a free sphere in dilute shear turns at rate / 2)."""

    def __init__(self, sim):
        self.sim, self.samples = sim, 0
        self.radial = np.zeros(GR_BINS)
        self.angle = np.zeros(ANGLE_BINS)
        self.spin = []

    def __call__(self):
        """Count the pairs of the current state."""
        from ..core.geometry import minimum_image

        s = self.sim.spheres
        if s is None:
            return
        self.spin.append(float(np.mean(s.omega[:, 1])))
        if len(s.centre) < 2:
            return
        a = self.sim.scene.spheres[0].radius
        i, j = np.triu_indices(len(s.centre), 1)
        d = minimum_image(s.centre[j] - s.centre[i], s.box_length, s.periodic, s.offset) / a
        r = np.sqrt(np.einsum("ij,ij->i", d, d))
        self.radial += np.histogram(r, GR_BINS, (2.0, GR_MAX))[0]
        near = (r < NEAR) & (np.abs(d[:, 1]) < 1.0)
        theta = np.mod(np.arctan2(d[near, 2], d[near, 0]), np.pi)
        self.angle += np.histogram(theta, ANGLE_BINS, (0.0, np.pi))[0]
        self.samples += 1

    def row(self):
        """g(r) at the bin centres (pairs over the ideal gas's in the same shells) and the angle counts."""
        n = len(self.sim.scene.spheres)
        a = self.sim.scene.spheres[0].radius
        edges = np.linspace(2.0, GR_MAX, GR_BINS + 1)
        shell = 4.0 / 3.0 * np.pi * (edges[1:] ** 3 - edges[:-1] ** 3) * a**3
        ideal = max(self.samples, 1) * 0.5 * n * (n - 1) * shell / float(np.prod(self.sim.decomp.length))
        spin = np.asarray(self.spin) / (0.5 * self.sim.scene.shear.rate)
        return {"spin_over_half_rate": float(spin.mean()) if len(spin) else None,
                "spin_over_half_rate_error": block_average(spin, BLOCKS)[1] if len(spin) >= BLOCKS else None,
                "r_over_a": list(0.5 * (edges[1:] + edges[:-1])), "g": list(self.radial / ideal),
                "samples": self.samples, "near_r_over_a": NEAR,
                "angle": list(np.linspace(0.0, np.pi, ANGLE_BINS + 1)[:-1] + 0.5 * np.pi / ANGLE_BINS),
                "angle_counts": [int(c) for c in self.angle]}


@dataclass(frozen=True)
class Point:
    """One run of the grid: ``kind`` "matrix" (the fluid alone) or "suspension"; phi and seed are 0 for the
    matrix. ``strain`` = (start-up, window) in units of strain."""

    kind: str
    wi: float
    phi: float
    seed: int
    a_dx: float
    box_a: float
    re: float
    beta: float
    strain: tuple

    def key(self):
        """What identifies the point's row in the output file (the restart skips rows with this key)."""
        return json.dumps(asdict(self), sort_keys=True)

    def matrix(self):
        """The matrix-only point of this point's fluid, box and lattice."""
        return Point("matrix", self.wi, 0.0, 0, self.a_dx, self.box_a, self.re, self.beta, self.strain)


def default_strain(wi):
    """(start-up, window) in strain: 1 + 2 for a Newtonian matrix, after max(3, 3 Wi) for 3 more with a
    polymer (its start-up decays over a few lambda)."""
    return (1.0, 2.0) if wi == 0 else (max(3.0, 3.0 * wi), 3.0)


def grid(phis, wis, seeds, a_dx, box_a, re, beta, strain=None):
    """The points of the grid in run order: for each Wi its matrix run, then every (phi, seed)."""
    out = []
    for wi in wis:
        st = tuple(strain) if strain is not None else default_strain(wi)
        m = Point("matrix", float(wi), 0.0, 0, float(a_dx), float(box_a), float(re), float(beta), st)
        out.append(m)
        out += [Point("suspension", m.wi, float(phi), int(s), m.a_dx, m.box_a, m.re, m.beta, st)
                for phi in phis for s in seeds]
    return out


def overrides(point, extra=()):
    """(scene name, overrides) of a point: the suspension-rheology scene or the fluid alone, at its size;
    ``extra`` (--set) goes to both, but for the suspension.* keys, which the matrix has no table for."""
    a = RADIUS
    dx = a / point.a_dx
    size = point.box_a * a
    eta = RHO * a * a / point.re  # rate 1
    fluid = ["fluid.beta=0.0", "fluid.relaxation_time=0.0"] if point.wi == 0 else \
        [f"fluid.beta={point.beta!r}", f"fluid.relaxation_time={point.wi!r}"]
    common = [f"domain.size=[{size!r}, {size!r}, {size!r}]", f"domain.dx={dx!r}", f"fluid.eta={eta!r}",
              f"fluid.rho={RHO!r}", f"fluid.c_s={size / (2 * MACH)!r}", "shear.rate=1.0",
              f"time.t_end={sum(point.strain)!r}", *fluid]
    if point.kind == "matrix":  # the suspension's fluid model (Hu-Adams), lattice and box, no spheres
        return "bulk-shear-newtonian", common + ["fluid.viscous_form='hu-adams'", "domain.jitter=0.1",
                                                 *(e for e in extra if not e.startswith("suspension."))]
    return "suspension-rheology", common + [f"suspension.phi={point.phi!r}", f"suspension.radius={a!r}",
                                            f"suspension.seed={point.seed}"] + list(extra)


def measure(point, comm, extra=()):
    """Run one point; its row (without the matrix ratios, `with_matrix` adds them)."""
    name, over = overrides(point, extra)
    t0 = time.perf_counter()
    sim = Simulation(load_scene(name, over), comm)
    sim.initialise()
    rest = -float(np.trace(sim.stress()["particle"])) / 3.0  # the shells' rest offset (module doc)
    pairs = PairStatistics(sim)
    parts = sample_stress(sim, point.strain[0], point.strain[1], SAMPLE, observe=pairs)
    wall = time.perf_counter() - t0
    tot = parts["total"]
    row = {"point": asdict(point), "key": point.key(), "set": list(extra),
           "sigma_zx": tot["zx"][0], "sigma_zx_error": tot["zx"][1],
           "Sigma_11": tot["xx"][0], "Sigma_11_error": tot["xx"][1], "Sigma_22": tot["zz"][0],
           "Sigma_22_error": tot["zz"][1], "Sigma_33": tot["yy"][0], "Sigma_33_error": tot["yy"][1],
           "N1": tot["N1"][0], "N1_error": tot["N1"][1], "N2": tot["N2"][0], "N2_error": tot["N2"][1],
           "parts": {p: {c: list(v) for c, v in d.items()} for p, d in parts.items()},
           "spheres": len(sim.scene.spheres), "particles": sim.n_total(), "steps": sim.step_count,
           "dt": sim.dt, "ranks": comm.Get_size(), "wall_s": round(wall, 1),
           "core_h": round(wall * comm.Get_size() / 3600.0, 4)}
    if sim.scene.spheres:
        volume = float(sim.decomp.length.prod())
        row["phi_actual"] = len(sim.scene.spheres) * sim.scene.spheres[0].volume / volume
        p, pe = parts["particle"]["p"]
        row.update(particle_pressure=p - rest, particle_pressure_error=pe, particle_pressure_rest=rest,
                   pairs=pairs.row())
    return row


def with_matrix(row, ref):
    """The suspension row's ratios to its matrix row: eta_r, N1 and N2 over the matrix's sigma_zx (eta_r's
    error with both runs' errors), and the particle-induced polymer shear stress (the polymer part's sigma_zx
    less the matrix's)."""
    z, ze = ref["sigma_zx"], ref["sigma_zx_error"]
    r = row["sigma_zx"] / z
    out = dict(row, matrix_key=ref["key"], eta_r=r,
               eta_r_error=abs(r) * float(np.hypot(row["sigma_zx_error"] / row["sigma_zx"], ze / z)),
               N1_over_matrix=row["N1"] / z, N1_over_matrix_error=row["N1_error"] / abs(z),
               N2_over_matrix=row["N2"] / z, N2_over_matrix_error=row["N2_error"] / abs(z))
    if "particle_pressure" in row:
        out.update(particle_pressure_over_matrix=row["particle_pressure"] / z,
                   particle_pressure_over_matrix_error=row["particle_pressure_error"] / abs(z))
    out["polymer_induced_zx"] = row["parts"]["polymer"]["zx"][0] - ref["parts"]["polymer"]["zx"][0]
    return out


def done_rows(path):
    """{key: row} of the finished rows already in the output file (none if it does not exist; the rows of a
    shortened smoke run, ``"result": "smoke"``, do not count)."""
    if not path or not os.path.exists(path):
        return {}
    with open(path) as f:
        rows = (json.loads(ln) for ln in f if ln.strip())
        return {r["key"]: r for r in rows if "key" in r and r.get("result") != "smoke"}
