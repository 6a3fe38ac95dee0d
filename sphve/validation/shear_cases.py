"""Validation cases of bulk rheology under Lees-Edwards shear (no walls): the stress tensor of
`Simulation.stress` against Newtonian and Oldroyd-B homogeneous shear (physics.md 8.3).

lees-edwards-newtonian: the time-averaged shear stress sigma_zx over the strain window gives eta within 1%,
and the velocity stays on the linear profile across the sliding boundary (no kink: the z-binned mean
deviation from rate (z - L/2) within 1% of rate L). lees-edwards-oldroyd-b: the polymer part of the
stress follows the exact homogeneous start-up (tau_zx = G c_xy, N1 = G (c_xx - c_yy), G = eta_p/lambda)
within 1% of its steady value at every sample time, and the total sigma_zx and N1 averaged over 4 to 6
lambda are within 1% (of eta rate and of 2 eta_p lambda rate^2) of the exact Oldroyd-B values averaged over
the same samples (full form, Wi = 0.5 and 2; N1 is still 9% below its steady value at 4 lambda).
"""

import time

import numpy as np

from ..core.simulation import Simulation
from ..run.loop import advance_guarded
from ..scene import load_scene
from . import analytic
from .report import bind_case, case_result

SIZE = dict(L=0.5, dx=0.025, eta=0.1, c_s=10.0, rate=1.0)
RESOLUTION = f"L/dx = {round(SIZE['L'] / SIZE['dx'])}"
TOL = 0.01
# TOL_QUICK = TOL: the quick forms run the same box at the same L/dx = 20 against the same exact
# references, over a shorter strain (Newtonian: the mean over strain 1 reads 1.0034 eta rate against
# 1.0038 over 4, docs/validation.md) or Wi = 0.5 to t = lambda (the start-up part of the full form)
TOL_QUICK = TOL
WIS = (0.5, 2.0)  # the full form's Weissenberg numbers


def _scene(case, beta, lam, t_end, overrides):
    """The bulk-shear scene of SIZE (flow x, gradient z) with the case's fluid."""
    name = "bulk-shear-oldroyd-b" if beta > 0 else "bulk-shear-newtonian"
    L, dx = SIZE["L"], SIZE["dx"]
    over = [f"domain.size=[{L}, {L}, {L}]", f"domain.dx={dx}", f"fluid.eta={SIZE['eta']}",
            f"fluid.beta={beta}", f"fluid.relaxation_time={lam}", f"shear.rate={SIZE['rate']}",
            f"time.t_end={t_end}", f"name='{case}'"]
    return load_scene(name, over + list(overrides))


def _profile_kink(sim, bins=10):
    """max over z bins of |mean(v_x - rate (z - L/2))| / (rate L) over the fluid (all ranks)."""
    sh, L = sim.scene.shear, sim.scene.domain.size[2]
    m = sim.fluid_mask()
    z, u = sim.p["x"][m, 2], sim.p["v"][m, 0]
    dev = u - sh.rate * (z - 0.5 * L)
    k = np.clip((z / L * bins).astype(int), 0, bins - 1)
    local = np.concatenate([np.bincount(k, dev, bins), np.bincount(k, None, bins)])
    tot = sim.decomp.sum(local)
    return float(np.max(np.abs(tot[:bins] / np.maximum(tot[bins:], 1))) / abs(sh.rate * L))


def _newtonian(case, comm, quick, overrides):
    eta, rate = SIZE["eta"], SIZE["rate"]
    strain = 1.0 if quick else 4.0
    scene = _scene(case, 0.0, 0.0, strain / rate, overrides)
    t0 = time.perf_counter()
    sim = Simulation(scene, comm)
    sim.initialise()
    samples, normal = [], []
    every = 0.05 / rate

    def sample():
        T = sim.stress()["total"]
        samples.append(T[2, 0])
        normal.append((T[0, 0] - T[2, 2], T[2, 2] - T[1, 1]))

    while sim.t < scene.time.t_end - 1e-9 * sim.dt:
        sample()
        advance_guarded(sim, sim.t + every)
    sample()
    eta_meas = float(np.mean(samples)) / rate
    err = abs(eta_meas / eta - 1)
    kink = _profile_kink(sim)
    params = {"eta": eta, "rate": rate, "strain": strain, "resolution": RESOLUTION,
              "viscous_form": scene.fluid.viscous_form, "samples": len(samples),
              "reference": "Newtonian shear stress eta rate; linear profile rate (z - L/2)"}
    tol = TOL_QUICK if quick else TOL
    return case_result(case, "|<sigma_zx>/(eta rate) - 1| over the strain window", err, tol, sim, t0, params,
                       {"eta_measured": eta_meas, "profile_kink": kink, "profile_tolerance": tol,
                        "N1_N2_over_eta_rate": (np.mean(normal, axis=0) / (eta * rate)).tolist(),
                        "sigma_zx_min_max": [float(min(samples)), float(max(samples))]},
                       checks=kink <= tol)


def _oldroyd_b(case, comm, quick, overrides):
    eta, rate, beta = SIZE["eta"], SIZE["rate"], 0.5
    eta_p = beta * eta
    wis = (0.5,) if quick else WIS
    t0 = time.perf_counter()
    runs, worst, sim = {}, 0.0, None
    for wi in wis:
        lam = wi / rate
        t_end = (1.0 if quick else 6.0) * lam
        scene = _scene(case, beta, lam, t_end, overrides)
        sim = Simulation(scene, comm)
        sim.initialise()
        G = eta_p / lam
        tau_ss, n1_ss = eta_p * rate, 2 * eta_p * lam * rate ** 2
        errs, late = {}, []
        for k in range(1, 11):
            tk = k * t_end / 10
            if not quick:
                # steady state: the totals every 0.05 / rate from 4 lambda on (the sheared lattice's pressure
                # part fluctuates by a few % of eta_s rate; lees-edwards-newtonian averages it the same way)
                while sim.t + 0.05 / rate < tk:
                    advance_guarded(sim, sim.t + 0.05 / rate)
                    if sim.t >= 4 * lam:
                        T = sim.stress()["total"]
                        ex = analytic.homogeneous_shear_conformation(sim.t, lam, rate)
                        zx_ex = (eta - eta_p) * rate + G * float(ex["c_xy"])  # solvent + polymer, exact
                        n1_ex = G * float(ex["c_xx"] - ex["c_yy"])
                        late.append((T[2, 0], zx_ex, T[0, 0] - T[2, 2], n1_ex, T[2, 2] - T[1, 1]))
            advance_guarded(sim, tk)
            st = sim.stress()
            ref = analytic.homogeneous_shear_conformation(sim.t, lam, rate)
            P = st["polymer"]
            e_tau = abs(P[2, 0] - G * float(ref["c_xy"])) / tau_ss
            e_n1 = abs((P[0, 0] - P[2, 2]) - G * float(ref["c_xx"] - ref["c_yy"])) / n1_ss
            errs[f"{sim.t / lam:.2f} lambda"] = max(e_tau, e_n1)
        run = {"lambda": lam, "startup_errors": errs, "max_startup_error": max(errs.values())}
        worst = max(worst, run["max_startup_error"])
        if late:  # 4 to 6 lambda: the total stress against the exact one (N1 still grows: (1 + s) e^-s)
            zx, zx_ex, n1, n1_ex, n2 = np.mean(late, axis=0)
            run.update(sigma_zx_measured=float(zx), sigma_zx_exact=float(zx_ex), N1_measured=float(n1),
                       N1_exact=float(n1_ex), N2_measured=float(n2), eta_error=abs(zx - zx_ex) / (eta * rate),
                       N1_error=abs(n1 - n1_ex) / n1_ss, steady_samples=len(late),
                       N1_minus_exact_min_max=[float(min(r[2] - r[3] for r in late)),
                                               float(max(r[2] - r[3] for r in late))])
            worst = max(worst, run["eta_error"], run["N1_error"])
        runs[f"Wi={wi:g}"] = run
    params = {"eta": eta, "beta": beta, "rate": rate, "Wi": list(wis),
              "resolution": RESOLUTION, "viscous_form": sim.scene.fluid.viscous_form,
              "reference": "exact homogeneous Oldroyd-B start-up (physics.md 8.3), its steady eta and "
                           "N1 = 2 eta_p lambda rate^2 as scales"}
    quantity = ("max rel. error of the polymer tau_zx and N1 in start-up (of their steady values)"
                + ("" if quick else "; total sigma_zx and N1 over 4-6 lambda against the exact"))
    return case_result(case, quantity, worst, TOL_QUICK if quick else TOL, sim, t0, params, {"runs": runs})


SHEAR_CASES = {
    "lees-edwards-newtonian": bind_case("lees-edwards-newtonian", _newtonian),
    "lees-edwards-oldroyd-b": bind_case("lees-edwards-oldroyd-b", _oldroyd_b),
}
