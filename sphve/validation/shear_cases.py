"""Validation cases of bulk rheology under Lees-Edwards shear (no walls): the stress tensor of
`Simulation.stress` against Newtonian and Oldroyd-B homogeneous shear (physics.md 8.3).

lees-edwards-newtonian: the time-averaged shear stress sigma_zx over the strain window gives eta within 1%,
and the velocity stays on the linear profile across the sliding boundary (no kink: the z-binned mean
deviation from rate (z - L/2) within 1% of rate L). lees-edwards-oldroyd-b: the polymer part of the
stress follows the exact homogeneous start-up (tau_zx = G c_xy, N1 = G (c_xx - c_yy), G = eta_p/lambda)
within 1% of its steady value at every sample time, and the steady total viscosity and N1 are within 1%
of eta and 2 eta_p lambda rate^2 (full form, Wi = 0.5 and 2).
"""

import time

import numpy as np

from ..scene import load_scene
from ..simulation import Simulation
from . import analytic
from .report import advance_to, case_result

SIZE = dict(L=0.5, dx=0.025, eta=0.1, c_s=10.0, rate=1.0)
RESOLUTION = f"L/dx = {round(SIZE['L'] / SIZE['dx'])}"
TOL = 0.01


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
    samples = []
    every = 0.05 / rate
    while sim.t < scene.time.t_end - 1e-9 * sim.dt:
        samples.append(sim.stress()["total"][2, 0])
        advance_to(sim, sim.t + every)
    samples.append(sim.stress()["total"][2, 0])
    eta_meas = float(np.mean(samples)) / rate
    err = abs(eta_meas / eta - 1)
    kink = _profile_kink(sim)
    params = {"eta": eta, "rate": rate, "strain": strain, "resolution": RESOLUTION,
              "viscous_form": scene.fluid.viscous_form, "samples": len(samples),
              "reference": "Newtonian shear stress eta rate; linear profile rate (z - L/2)"}
    res = case_result(case, "|<sigma_zx>/(eta rate) - 1| over the strain window", err, TOL, sim, t0, params,
                      {"eta_measured": eta_meas, "profile_kink": kink, "profile_tolerance": TOL,
                       "sigma_zx_min_max": [float(min(samples)), float(max(samples))]})
    res["passed"] = bool(res["passed"] and kink <= TOL)
    return res


def _oldroyd_b(case, comm, quick, overrides):
    eta, rate, beta = SIZE["eta"], SIZE["rate"], 0.5
    eta_p = beta * eta
    wis = (0.5,) if quick else (0.5, 2.0)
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
            advance_to(sim, k * t_end / 10)
            st = sim.stress()
            ref = analytic.homogeneous_shear_conformation(sim.t, lam, rate)
            P = st["polymer"]
            e_tau = abs(P[2, 0] - G * float(ref["c_xy"])) / tau_ss
            e_n1 = abs((P[0, 0] - P[2, 2]) - G * float(ref["c_xx"] - ref["c_yy"])) / n1_ss
            errs[f"{sim.t / lam:.2f} lambda"] = max(e_tau, e_n1)
            if sim.t >= 5 * lam - 1e-9:
                T = st["total"]
                late.append((T[2, 0] / rate, T[0, 0] - T[2, 2], T[2, 2] - T[1, 1]))
        run = {"lambda": lam, "startup_errors": errs, "max_startup_error": max(errs.values())}
        worst = max(worst, run["max_startup_error"])
        if late:  # steady state: 5 and 6 lambda
            eta_m, n1_m, n2_m = np.mean(late, axis=0)
            run.update(eta_measured=float(eta_m), N1_measured=float(n1_m), N2_measured=float(n2_m),
                       eta_error=abs(eta_m / eta - 1), N1_error=abs(n1_m / n1_ss - 1))
            worst = max(worst, run["eta_error"], run["N1_error"])
        runs[f"Wi={wi:g}"] = run
    params = {"eta": eta, "beta": beta, "rate": rate, "Wi": list(wis),
              "resolution": RESOLUTION, "viscous_form": sim.scene.fluid.viscous_form,
              "reference": "exact homogeneous Oldroyd-B start-up (physics.md 8.3); steady eta, N1 = 2 eta_p "
                           "lambda rate^2"}
    quantity = ("max rel. error of the polymer tau_zx and N1 in start-up (of their steady values)"
                + ("" if quick else "; steady total eta and N1"))
    return case_result(case, quantity, worst, TOL, sim, t0, params, {"runs": runs})


def _case(name, func):
    return lambda comm, quick, overrides: func(name, comm, quick, overrides)


SHEAR_CASES = {
    "lees-edwards-newtonian": _case("lees-edwards-newtonian", _newtonian),
    "lees-edwards-oldroyd-b": _case("lees-edwards-oldroyd-b", _oldroyd_b),
}
