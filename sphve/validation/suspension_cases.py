"""Suspension rheology under Lees-Edwards shear: the stress tensor of `Simulation.stress` with spheres.

dilute-suspension-viscosity (sphve validate only): one free, neutrally buoyant sphere (a/dx = 4) in the middle
of a periodic box of L = 24, 20, 17 dx (phi = 0.0194, 0.0335, 0.0546) in a sheared Newtonian fluid; eta_r is
the time-averaged sigma_zx over one strain period (the sheared image lattice repeats every unit of strain)
after one unit of start-up, divided by that of a fluid-only run at the same resolution. (eta_r - 1)/phi,
fitted linearly in phi and extrapolated to phi -> 0, must be within 10% of Einstein's 2.5.
Report only, in the same result: a dense point, the suspension-rheology scene at phi = 0.3 in a Newtonian
matrix (37 random spheres, a/dx = 2.5), next to the correlations of Krieger & Dougherty, Eilers and
Batchelor & Green.
"""

import time

import numpy as np

from ..analysis.statistics import block_average
from ..bodies.rigid import quat_from_rotation_vector
from ..core.simulation import Simulation
from ..run.loop import advance_guarded
from ..scene import load_scene
from .report import SMOKE, bind_case, case_result

#: The dilute runs: resolution, fluid, shear; box sizes in dx (one sphere of radius A_DX dx each).
DILUTE = dict(dx=0.025, a_dx=4, boxes=(24, 20, 17), eta=0.1, c_s=10.0, rate=1.0)
EINSTEIN = 2.5
TOL = 0.10
# The quick form (the L = 24 dx box alone: (eta_r - 1)/phi at phi = 0.0194, no extrapolation) is a smoke
# run: that one point's block standard error, 0.0058 in eta_r (docs/validation.md), is 0.30 in [eta], 12% of
# 2.5, more than TOL itself, and its O(phi) term is not removed: no bound can be justified for it
TOL_QUICK = SMOKE
START, WINDOW = 1.0, 1.0  # strain before averaging, strain averaged (one period of the image lattice)
SAMPLE = 0.02  # strain between stress samples


def static_sphere_stress(tilt, centre=0.25, shells=None, comm=None, part="total"):
    """The total stress of one sphere (a = 0.1 = 4 dx) in a 0.5 box of fluid at rest (rate 1e-9) on an
    unjittered lattice, its body turned about y by ``tilt``, after one evaluation of the rates. A uniform
    pressure should leave no anisotropic part: what is left is the discretisation's (docs/validation.md).
    ``part``: which entry of `Simulation.stress` (None: all of them, the dict)."""
    from mpi4py import MPI

    sphere = f"centre=[{centre}, {centre}, {centre}], radius=0.1" + (f", shells='{shells}'" if shells else "")
    sim = Simulation(load_scene("bulk-shear-newtonian", ["shear.rate=1e-9", "domain.jitter=0.0",
                                                         f"spheres=[{{{sphere}}}]"]), comm or MPI.COMM_SELF)
    s = sim.spheres
    s.quat[0] = quat_from_rotation_vector([0.0, tilt, 0.0])
    s.refresh(sim.p)
    s.place(sim.p["x"], sim.p["v"], sim.p["body"], sim.p["gid"], s.rows)
    sim.evaluate_rates()
    parts = sim.stress()
    return parts if part is None else parts[part]


#: The stress parts of `Simulation.stress` that `sample_stress` averages, and the components of each:
#: sigma_zx, the normal stresses, N1 = xx - zz and N2 = zz - yy (flow x, gradient z, vorticity y).
PARTS = ("kinetic", "pressure", "viscous", "polymer", "lubrication", "repulsion", "total", "stresslet",
         "particle")
COMPONENTS = ("zx", "xx", "yy", "zz", "N1", "N2", "p")  # p: the mean pressure -trace/3
BLOCKS = 5


class SampleProgress:
    """Where `sample_stress` is in its run: the samples so far (samples x parts x components), whether the
    window has started, and the end time of the advance under way (None between advances). A point run in
    pieces (`rheometer.Pieces`) saves it with the simulation and hands it back to continue."""

    def __init__(self, rows=None, window_started=False, target=None):
        self.rows = [] if rows is None else rows
        self.window_started, self.target = window_started, target

    def state(self):
        """A JSON-ready dict of the progress (floats keep their repr: the continuation is exact)."""
        return {"rows": self.rows, "window_started": self.window_started, "target": self.target}


def sample_stress(sim, start, window, every, observe=None, each=None, progress=None):
    """Run to start + window, sampling `Simulation.stress` every ``every`` from ``start`` on; returns
    {part: {component: (mean, error)}} over `COMPONENTS`, each error from `BLOCKS` block averages of its own
    series (N1 and N2 blocked as differences, so the correlation of their terms is kept). ``observe``: a
    callable run at each sample too; ``each(sim)``: called after every step (a piece's save and stop);
    ``progress``: a `SampleProgress` to continue (a new one if None), updated as the run goes."""
    pr = SampleProgress() if progress is None else progress
    if not pr.window_started:
        pr.target = start
        advance_guarded(sim, start, each=each)
        sim.stress()  # restarts the lubrication average at the window's start
        pr.window_started, pr.target = True, None
    while pr.target is not None or sim.t < start + window - 1e-9 * sim.dt:
        if pr.target is None:
            pr.target = sim.t + every
        advance_guarded(sim, pr.target, each=each)
        pr.target = None
        s = sim.stress()
        if observe is not None:
            observe()
        pr.rows.append([[s[p][2, 0], s[p][0, 0], s[p][1, 1], s[p][2, 2], s[p][0, 0] - s[p][2, 2],
                         s[p][2, 2] - s[p][1, 1], -np.trace(s[p]) / 3.0] for p in PARTS])
    arr = np.asarray(pr.rows)  # (samples, parts, components)
    return {p: {c: block_average(arr[:, k, m], BLOCKS) for m, c in enumerate(COMPONENTS)}
            for k, p in enumerate(PARTS)}


def mean_stress(sim, start, window, every):
    """Run to start + window (in time), sampling the total stress every ``every`` from ``start`` on; returns
    a dict of the means of sigma_zx, N1 = sigma_xx - sigma_zz and N2 = sigma_zz - sigma_yy over the samples
    and their standard errors from 5 block averages (``sigma_zx_error``, ``N1_error``, ``N2_error``)."""
    tot = sample_stress(sim, start, window, every)["total"]
    out = {}
    for name, c in (("sigma_zx", "zx"), ("N1", "N1"), ("N2", "N2")):
        out[name], out[name + "_error"] = tot[c]
    return out


def _box(L, sphere, overrides):
    p = DILUTE
    size = L * p["dx"]
    over = [f"domain.size=[{size}, {size}, {size}]", f"domain.dx={p['dx']}", "domain.jitter=0.0",
            f"fluid.eta={p['eta']}", f"fluid.c_s={p['c_s']}", f"shear.rate={p['rate']}",
            f"time.t_end={(START + WINDOW) / p['rate']}", "fluid.viscous_form='hu-adams'"]
    if sphere:
        h = 0.5 * size
        over.append(f"spheres=[{{centre=[{h}, {h}, {h}], radius={p['a_dx'] * p['dx']}}}]")
    return load_scene("bulk-shear-newtonian", over + list(overrides))


def _dense(comm, overrides):
    """The suspension-rheology scene at phi = 0.3 in a Newtonian matrix: eta_r against correlations."""
    over = ["suspension.phi=0.3", "suspension.min_gap=0.05", "fluid.beta=0.0", "fluid.relaxation_time=0.0",
            "time.t_end=3.0"]
    sim = Simulation(load_scene("suspension-rheology", over + list(overrides)), comm)
    sim.initialise()
    rate = sim.scene.shear.rate
    m = mean_stress(sim, 1.0 / rate, 2.0 / rate, SAMPLE / rate)
    fluid = Simulation(load_scene("bulk-shear-newtonian", ["time.t_end=1.0", "fluid.viscous_form='hu-adams'"]
                                  + list(overrides)), comm)
    fluid.initialise()
    zx0 = mean_stress(fluid, 0.5, 0.5, SAMPLE)["sigma_zx"]
    phi = len(sim.scene.spheres) * sim.scene.spheres[0].volume / float(np.prod(sim.decomp.length))
    kd = (1 - phi / 0.63) ** (-2.5 * 0.63)
    eilers = (1 + 1.25 * phi / (1 - phi / 0.64)) ** 2
    bg = 1 + 2.5 * phi + 5.2 * phi ** 2
    return {"phi": float(phi), "spheres": len(sim.scene.spheres), "eta_r": m["sigma_zx"] / zx0,
            "eta_r_error": m["sigma_zx_error"] / zx0, "N1_over_eta_rate": m["N1"] / zx0,
            "N1_error": m["N1_error"] / zx0, "N2_over_eta_rate": m["N2"] / zx0,
            "N2_error": m["N2_error"] / zx0,
            "published": {"Krieger-Dougherty (1959), phi_m = 0.63, [eta] = 2.5": kd,
                          "Eilers (1941), 1.25, phi_m = 0.64": eilers,
                          "Batchelor & Green (1972), 1 + 2.5 phi + 5.2 phi^2 (dilute limit)": bg},
            "a_over_dx": sim.scene.spheres[0].radius / sim.scene.domain.dx}


def _dilute(case, comm, quick, overrides):
    p = DILUTE
    t0 = time.perf_counter()
    every = SAMPLE / p["rate"]
    fluid = Simulation(_box(p["boxes"][1], False, overrides), comm)
    fluid.initialise()
    zx0 = mean_stress(fluid, START / p["rate"], WINDOW / p["rate"], every)["sigma_zx"]
    runs, phis, ks = [], [], []
    sim = fluid
    for L in p["boxes"][:1] if quick else p["boxes"]:
        sim = Simulation(_box(L, True, overrides), comm)
        sim.initialise()
        m = mean_stress(sim, START / p["rate"], WINDOW / p["rate"], every)
        phi = 4 / 3 * np.pi * p["a_dx"] ** 3 / L ** 3
        eta_r = m["sigma_zx"] / zx0
        runs.append({"L_dx": L, "phi": phi, "eta_r": eta_r, "eta_r_error": m["sigma_zx_error"] / zx0,
                     "intrinsic": (eta_r - 1) / phi, "N1_over_eta_rate": m["N1"] / zx0,
                     "N1_error": m["N1_error"] / zx0, "N2_over_eta_rate": m["N2"] / zx0,
                     "N2_error": m["N2_error"] / zx0,
                     "sphere_omega_y": float(sim.spheres.omega[0, 1])})
        phis.append(phi)
        ks.append((eta_r - 1) / phi)
    if len(phis) > 1:
        slope, k0 = np.polyfit(phis, ks, 1)
    else:
        slope, k0 = 0.0, ks[0]
    err = abs(k0 / EINSTEIN - 1)
    params = {**DILUTE, "strain_start": START, "strain_window": WINDOW,
              "Re_a": p["rate"] * (p["a_dx"] * p["dx"]) ** 2 / p["eta"],
              "reference": "Einstein (1906, 1911): eta_r = 1 + 2.5 phi; eta_r normalised by a fluid-only run"}
    extra = {"fluid_sigma_zx": zx0, "fluid_eta": zx0 / p["rate"], "runs": runs,
             "extrapolated_intrinsic_viscosity": float(k0), "slope": float(slope)}
    if not quick:
        extra["dense"] = _dense(comm, overrides)
    return case_result(case, "|[eta] / 2.5 - 1|, [eta] = (eta_r - 1)/phi extrapolated to phi -> 0",
                       err, TOL_QUICK if quick else TOL, sim, t0, params, extra)


SUSPENSION_CASES = {
    "dilute-suspension-viscosity": bind_case("dilute-suspension-viscosity", _dilute),
}
