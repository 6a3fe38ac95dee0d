"""Validation cases of the short-range sphere interactions (issue 13): lubrication with the SPH far field,
repulsion, closed boxes, and stiff cases. Lengths in units of the sphere radius a = 1; rho = 1.
"""

import math
import time

import numpy as np

from ..core.geometry import minimum_image
from ..core.simulation import Simulation
from ..run.loop import advance_guarded
from ..scene import load_scene
from . import analytic
from .pair_trajectory import crossing
from .report import SMOKE, case_result

GAPS = (1.0, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01)  # gaps s/a at which the approach velocity is compared


def _fluid(eta, c_s):
    return {"eta": eta, "c_s": c_s}


def squeeze_scene(res=5, box=10, s0=1.2, U=0.05, ma=0.05, eta=1.0, wall=False, force_factor=1.0, extra=None):
    """Two equal spheres (or, with ``wall``, one sphere above the floor of a z-channel) driven towards each
    other by constant forces of the size that moves an isolated sphere at U (Re = U a/nu), starting at gap
    s0; a periodic box of side ``box`` (a z-channel of that height with ``wall``)."""
    L = float(box)
    F = 6 * math.pi * eta * U * force_factor
    d = {"name": "squeeze-wall" if wall else "squeeze-pair",
         "domain": {"size": [L, L, L], "dx": 1.0 / res},
         "fluid": _fluid(eta, U / ma), "time": {"t_end": 1e9}}
    if wall:
        d["walls"] = {"normal": "z"}
        d["lubrication"] = {"walls": True}
        d["spheres"] = [{"centre": [L / 2, L / 2, 1.0 + s0], "radius": 1.0, "force": [0.0, 0.0, -F]}]
    else:
        half = 1.0 + 0.5 * s0
        d["spheres"] = [{"centre": [L / 2 - half, L / 2, L / 2], "radius": 1.0, "force": [F, 0.0, 0.0]},
                        {"centre": [L / 2 + half, L / 2, L / 2], "radius": 1.0, "force": [-F, 0.0, 0.0]}]
    if extra:
        for table, values in extra.items():
            d.setdefault(table, {}).update(values)
    return d, F


def prescribed_squeeze_scene(res, box, s0, wall=False, speed=1.0, c_s=None, rho0=None,
                             boundary_pressure=None):
    """`squeeze_scene` with the spheres in prescribed motion and lubrication off, for measuring what SPH alone
    resists along a prescribed trajectory (scripts/studies/lubrication_calibration.py and
    squeeze_resolved_force.py); ``speed`` scales the driving force F (returned) and so the trajectory's
    speed at every gap."""
    d, F = squeeze_scene(res, box, s0=s0, wall=wall, force_factor=speed)
    for sp in d["spheres"]:
        sp.update(motion="prescribed", force=[0.0, 0.0, 0.0])
    d["lubrication"] = {"enabled": False}
    for key, value in (("c_s", c_s), ("rho0", rho0), ("boundary_pressure", boundary_pressure)):
        if value:
            d["fluid"][key] = value
    return d, F


def _gap(sim, wall):
    """Current surface gap s: sphere-sphere, or sphere 0 to the z = 0 wall."""
    s = sim.spheres
    if wall:
        return float(s.centre[0, 2] - 1.0)
    return float(np.linalg.norm(s.centre[1] - s.centre[0]) - 2.0)


def squeeze_run(case, comm, res, box, gaps, overrides=(), wall=False, t_factor=3.0, dt=None, s0=1.2):
    """Run a squeeze until the smallest gap of ``gaps`` is passed; returns (sim, samples (t, s, U), F)."""
    d, F = squeeze_scene(res, box, s0=s0, wall=wall)
    if dt is not None:
        d["time"]["dt"] = dt
    scene = load_scene(d, overrides)
    sim = Simulation(scene, comm)
    sim.initialise()
    eta = scene.fluid.eta
    samples = []
    target = min(gaps)
    # time budget: t_factor times the time the exact resistance needs to close from s0 to the last gap
    t_max = t_factor * _closing_time(F, eta, s0, target, wall)
    s_prev, t_prev = _gap(sim, wall), sim.t

    def sample(sim):
        nonlocal s_prev, t_prev
        s = _gap(sim, wall)
        # the approach speed from the motion itself (the gap closes at twice each sphere's speed), at the
        # step's mid-point: the end-of-step velocity is not what moved the spheres
        u = (s_prev - s) / (sim.t - t_prev) / (1.0 if wall else 2.0)
        samples.append((0.5 * (sim.t + t_prev), 0.5 * (s + s_prev), u))
        s_prev, t_prev = s, sim.t

    advance_guarded(sim, until=lambda sim: s_prev <= 0.9 * target or sim.t > t_max, each=sample)
    return sim, np.array(samples), F


def _closing_time(F, eta, s0, s1, wall, n=400):
    """Time for the exact resistance law to take the gap from s0 to s1 (quasi-steady Stokes)."""
    s = np.geomspace(s1, s0, n)
    if wall:
        lam = np.array([analytic.squeeze_wall_factor(1.0 + x) for x in s])
        u = F / (6 * math.pi * eta * lam)
    else:
        lam = np.array([analytic.squeeze_pair_factor(1.0 + 0.5 * x) for x in s])
        u = 2 * F / (6 * math.pi * eta * lam)  # the gap closes at twice each sphere's speed
    return float(np.trapezoid(1.0 / u, s))


def squeeze_errors(samples, F, eta, gaps, wall):
    """Approach speed at each gap (interpolated in log s) against the exact resistance."""
    s, u = samples[:, 1], samples[:, 2]
    order = np.argsort(s)
    rows = []
    for g in gaps:
        if g < s.min() or g > s.max():
            rows.append({"gap": g, "U": None, "U_ref": None, "error": None})
            continue
        u_g = float(np.interp(np.log(g), np.log(s[order]), u[order]))
        lam = analytic.squeeze_wall_factor(1.0 + g) if wall else analytic.squeeze_pair_factor(1.0 + 0.5 * g)
        u_ref = F / (6 * math.pi * eta * lam)
        rows.append({"gap": g, "U": u_g, "U_ref": u_ref, "error": u_g / u_ref - 1})
    return rows


# s0 = 2.5: the flow around the spheres needs ~20 a^2/nu from the impulsive start to become quasi-steady
# (starting at 1.2 a the first gap still sees 8% of transient resistance, docs/validation.md). The quick
# form: an 8a box from 1.5 a (in a 6a box from 0.8 a the pair's periodic images and the start add
# resistance: -12% at 0.1 a with the 1 dx cut-off, against -8.9% in the 8a box). tol_quick = tol: the
# reference is exact and the 8a box keeps the images and the start within it (tests/validation/test_quick.py;
# at the default 2 dx cut-off both forms read the same known shortfall, docs/validation.md)
# tol 5%: issue 28's gate for the calibrated lubrication (every gap 0.5 a ... 0.01 a); s = 1 a (far field,
# box, start) is reported, not judged (FAR_GAP).
SQUEEZE = dict(res=5, box=10, s0=2.5, res_quick=4, box_quick=8, s0_quick=1.5, gaps_quick=(0.5, 0.2, 0.1),
               tol=0.05, tol_quick=0.05)
FAR_GAP = 1.0


def _squeeze(case, comm, quick, overrides, wall=False, res=None):
    """Two spheres (or a sphere and a wall) squeezed by constant forces: approach speed against the exact
    Stokes resistance (physics.md 8.5) at gaps 1a ... 0.01a (SPH far field and lubrication together).
    ``res`` (a/dx) replaces the form's resolution (`sphve study` runs the quick form's geometry at each)."""
    p = SQUEEZE
    form = ("res_quick", "box_quick", "s0_quick") if quick else ("res", "box", "s0")
    level, box, s0 = (p[k] for k in form)
    res = res or level
    gaps = p["gaps_quick"] if quick else GAPS
    t0 = time.perf_counter()
    sim, samples, F = squeeze_run(case, comm, res, box, gaps, overrides, wall=wall, s0=s0)
    eta = sim.scene.fluid.eta
    rows = squeeze_errors(samples, F, eta, gaps, wall)
    missing = [r["gap"] for r in rows if r["error"] is None]
    err = max((abs(r["error"]) for r in rows if r["error"] is not None and r["gap"] < FAR_GAP),
              default=math.inf)
    if missing:
        err = math.inf
    ref = "Brenner (1961) sphere-wall series" if wall else "two-sphere free-surface series"
    form = f", quick form ({box}a box from {s0} a)" if quick else ""
    lub = sim.scene.lubrication
    params = {"Re": 0.05, "Ma": 0.05, "resolution": f"a/dx = {res}{form}", "box": f"{box}a",
              "lubrication": (f"{lub.form}" if lub.form == "calibrated" else f"shifted at {lub.cutoff} dx"),
              "reference": f"{ref}, physics.md 8.5"}
    extra = {"gaps": rows, "min_gap": float(samples[:, 1].min()), "missing_gaps": missing,
             "sweeps_last": next((t.sweeps for t in sim.terms if hasattr(t, "sweeps")), None)}
    return case_result(case, "max |U/U_exact - 1| over the gaps", err, p["tol_quick"] if quick else p["tol"],
                       sim, t0, params, extra)


# --- slide-wall ---------------------------------------------------------------------------------------------

# Issue 28's tangential mode: a sphere translating parallel to the floor without rotating, at a/dx 4 in the
# calibration's 10a x 10a x 10a channel; the periodic images drag a mean flow that enters as 1/L^2, so the
# row measures it itself at BOX_GAPS in a 20a box and extrapolates, interpolating the factor linearly in s
# (docs/validation.md). tol 5%: the gate on the force at s = 0.1-0.5 a; tol_quick = tol (the same
# a/dx and reference at one gap). The torque is reported: the tangential lubrication has no torque yet
# (issue 29), and Chaoui & Feuillebois's torque series holds to ~4% only below 0.13 a.
SLIDE = dict(res=4, box=10.0, big=20.0, height=10.0, t_end=16.0, gaps=(0.1, 0.2, 0.3, 0.5), gaps_quick=(0.2,),
             box_gaps=(0.2, 0.5), box_gaps_quick=(0.2,), tol=0.05, tol_quick=0.05)


def slide_scene(res, box, height, gap, speed=1.0, U=0.05, ma=0.05, pair=False, spin=0.0):
    """A sphere of radius 1 translating along x at ``speed`` U without rotating (prescribed motion) at surface
    gap ``gap`` above the floor of a z-channel ``height`` tall, periodic in x and y with period ``box``;
    lubrication off (what SPH alone resists; Re = U a/nu = 0.05, Ma 0.05 as the squeezes). ``spin`` turns
    it about y at spin U/a as well (1: rolling, the surface point nearest the floor at rest). With ``pair``,
    two spheres one above the other (line of centres along z) sliding past each other at -+U along x in a
    periodic cube of side ``box`` (``height`` unused): the pair's tangential mode, no net force."""
    d = {"name": "slide-pair" if pair else "slide-wall", "fluid": {"eta": 1.0, "c_s": U / ma},
         "time": {"t_end": 1e9}, "lubrication": {"enabled": False}}
    u = speed * U
    if pair:
        half = 1.0 + 0.5 * gap
        d["domain"] = {"size": [box, box, box], "dx": 1.0 / res}
        d["spheres"] = [{"centre": [box / 2, box / 2, box / 2 + sign * half], "radius": 1.0,
                         "motion": "prescribed", "velocity": [-sign * u, 0.0, 0.0]} for sign in (-1, 1)]
    else:
        d["domain"] = {"size": [box, box, height], "dx": 1.0 / res}
        d["walls"] = {"normal": "z"}
        d["spheres"] = [{"centre": [box / 2, box / 2, 1.0 + gap], "radius": 1.0, "motion": "prescribed",
                         "velocity": [u, 0.0, 0.0], "omega": [0.0, spin * u, 0.0]}]
    return d, u


def slide_run(comm, res, box, height, gap, t_end, speed=1.0, overrides=(), pair=False, spin=0.0):
    """The SPH force and torque on the sliding (``spin`` 1: rolling) sphere (with ``pair``, the lower one,
    moving at +U): means of F_x/(6 pi eta a U), T_y/(8 pi eta a^2 U) and F_z/(6 pi eta a U) over the last
    fifth of t_end, with the fifth before (the drift); (dict, sim)."""
    d, u = slide_scene(res, box, height, gap, speed, pair=pair, spin=spin)
    scene = load_scene(d, overrides)
    sim = Simulation(scene, comm)
    s = sim.spheres
    sim.initialise()
    rows = []

    def sample(sim):
        rows.append((sim.t, -s.force[0, 0] / (6 * math.pi * u), s.torque[0, 1] / (8 * math.pi * u),
                     s.force[0, 2] / (6 * math.pi * u)))

    advance_guarded(sim, t_end, each=sample)  # (a SPHVE_SMOKE run stops at its cap: SmokeStop, a smoke row)
    rows = np.array(rows)
    t = rows[:, 0]
    late = t > 0.8 * t_end
    prev = (t > 0.6 * t_end) & ~late
    fl = scene.fluid
    out = {"res": res, "box": box, "height": box if pair else height, "pair": pair, "spin": spin,
           "gap_a": gap,
           "s_dx": gap * res, "speed": speed, "t_end": t_end, "c_s": fl.c_s, "rho0": fl.rho0,
           "Ma": u / fl.c_s,
           "P0_a_over_eta_U": fl.c_s**2 * (fl.rho - fl.rho0) / (fl.eta * u),
           "F_sph": float(rows[late, 1].mean()), "F_sph_prev": float(rows[prev, 1].mean()),
           "T_sph": float(rows[late, 2].mean()), "T_sph_prev": float(rows[prev, 2].mean()),
           "Fz_sph": float(rows[late, 3].mean()), "steps": sim.step_count}
    return out, sim


def extrapolate_box(small, big, box, box_big):
    """The L -> infinity value of a quantity measured in square periodic boxes box < box_big, taking the
    images' effect as 1/L^2 (the mean flow a square array drags)."""
    return big + (big - small) / ((box_big / box) ** 2 - 1)


def _slide(case, comm, quick, overrides, spin=0.0):
    """A sphere sliding along a wall without rotating (prescribed motion; with ``spin`` 1 rolling without
    slipping, Omega = U/a): the SPH force and torque, box-extrapolated, plus the tangential lubrication of
    the scene's model at each gap (with ``lubrication.torques`` its torque and the rotation's share), against
    Goldman, Cox & Brenner (1967): O'Neill's exact series (`wall_resistance`), F* = F*_t + spin F*_r and
    T* = T*_t + spin T*_r. The error is the larger of the force's and the torque's at each gap."""
    from ..physics.shortrange import lubrication_wall
    from ..physics.spin_lubrication import wall_slide_roll
    from ..terms.short_range import coefficients
    from .wall_resistance import wall_resistance

    p = SLIDE
    t0 = time.perf_counter()
    gaps = p["gaps_quick"] if quick else p["gaps"]
    box_gaps = p["box_gaps_quick"] if quick else p["box_gaps"]
    small = {}
    sim = None
    for g in gaps:
        small[g], sim = slide_run(comm, p["res"], p["box"], p["height"], g, p["t_end"], overrides=overrides,
                                  spin=spin)
    big = {g: slide_run(comm, p["res"], p["big"], p["height"], g, p["t_end"], overrides=overrides,
                        spin=spin)[0] for g in box_gaps}
    m_f = [extrapolate_box(small[g]["F_sph"], big[g]["F_sph"], p["box"], p["big"]) / small[g]["F_sph"]
           for g in box_gaps]
    d_t = [extrapolate_box(small[g]["T_sph"], big[g]["T_sph"], p["box"], p["big"]) - small[g]["T_sph"]
           for g in box_gaps]
    # the lubrication of the scene's own model (the calibrated sigma_t by default), at a lubricated copy
    d, _ = slide_scene(p["res"], p["box"], p["height"], box_gaps[0], spin=spin)
    d["lubrication"] = {"enabled": True, "walls": True}
    lubricated = load_scene(d, overrides)
    k = coefficients(lubricated)
    rows = []
    for g in gaps:
        r = small[g]
        lub = lubrication_wall(g, 1.0, k)[1]  # on U = 1 (the rows are per unit U, a = eta = 1)
        f_lub, t_lub = wall_slide_roll(lub, spin, k.eta, k.torques)
        m = float(np.interp(g, box_gaps, m_f))
        f = m * r["F_sph"] + f_lub
        ft, tt, fr, tr = wall_resistance(g)
        f_ref, t_ref = -(ft + spin * fr), tt + spin * tr
        torque = r["T_sph"] + float(np.interp(g, box_gaps, d_t)) + t_lub
        rows.append({"gap": g, "F_sph": r["F_sph"], "F_sph_box_corrected": m * r["F_sph"], "F_lub": f_lub,
                     "F": f, "F_ref": f_ref, "F_error": f / f_ref - 1, "T_sph": r["T_sph"], "T_lub": t_lub,
                     "T": torque, "T_ref": t_ref, "T_error": torque / t_ref - 1,
                     "error": max(abs(f / f_ref - 1), abs(torque / t_ref - 1)),
                     "drift": r["F_sph"] / r["F_sph_prev"] - 1, "T_drift": r["T_sph"] / r["T_sph_prev"] - 1})
    err = max(r["error"] for r in rows)
    params = {"Re": 0.05, "Ma": 0.05, "resolution": f"a/dx = {p['res']}",
              "motion": "rolling without slipping" if spin else "sliding without rotating",
              "box": f"{p['box']:g}a x {p['box']:g}a periodic, {p['height']:g}a channel; {p['big']:g}a at "
                     f"s = {', '.join(map(str, box_gaps))} a for the 1/L^2 box extrapolation",
              "lubrication": f"{lubricated.lubrication.form}, torques {'on' if k.torques else 'off'}",
              "reference": "Goldman, Cox & Brenner (1967): O'Neill's series (validation.wall_resistance)"}
    extra = {"gaps": rows, "box_gaps": list(box_gaps), "box_factor_F": m_f, "box_shift_T": d_t,
             "big_box": list(big.values())}
    return case_result(case, "max over the gaps of |F/F_GCB - 1| and |T/T_GCB - 1|", err,
                       p["tol_quick"] if quick else p["tol"], sim, t0, params, extra)


# --- settle-floor ------------------------------------------------------------------------------------------

# tau = 8: the equilibrium gap (0.27 a) leaves about one particle spacing between sphere and floor at a/dx = 4
# tol_quick = tol: the same a/dx = 4 against the same exact balance at hydrostatic rest (the quick form
# drops only the fluid-at-rest criterion, docs/validation.md; tests/validation/test_quick.py)
SETTLE = dict(res=4, box=(5.0, 5.0, 6.0), s0=1.0, U=0.05, res_quick=4, box_quick=(4.0, 4.0, 4.0),
              s0_quick=0.5, U_quick=0.2, ma=0.05, tau=8.0, tol=0.10, tol_quick=0.10, rest_tol=1e-3)


def settle_scene(res, box, s0, U=0.05, ma=0.05, tau=20.0, closed=True):
    """A sphere of density 2 settling onto the floor of a box closed on all six faces (``closed``; else a
    z-channel, periodic in x and y), with sphere-wall repulsion (Eq. 9) of F_rep = the net weight; the force
    moves an isolated sphere at U (Re = U a/nu)."""
    F = 6 * math.pi * 1.0 * U  # eta = a = 1
    Lx, Ly, Lz = box
    walls = [{"normal": "z"}, {"normal": "x"}, {"normal": "y"}] if closed else [{"normal": "z"}]
    d = {"name": "settle-floor", "domain": {"size": [Lx, Ly, Lz], "dx": 1.0 / res},
         "fluid": _fluid(1.0, U / ma), "walls": walls,
         "spheres": [{"centre": [Lx / 2, Ly / 2, 1.0 + s0], "radius": 1.0, "density": 2.0,
                      "force": [0.0, 0.0, -F]}],
         "repulsion": {"force": F, "tau": tau, "walls": True}, "time": {"t_end": 1e9}}
    return d, F


def equilibrium_gap(F, F_rep, tau, cut=5.0):
    """The gap where Eq. 9 (shifted at cut/tau) balances F: solves e/(1-e) - e5/(1-e5) = F/(F_rep tau)."""
    e5 = math.exp(-cut)
    r = F / (F_rep * tau) + e5 / (1 - e5)
    return math.log(1 + 1 / r) / tau


def _settle(case, comm, quick, overrides):
    """A heavy sphere settles onto the floor of a closed box: it comes to rest at the gap where the
    repulsion balances its net weight, no fluid particle enters the sphere or a wall, and the fluid comes to
    rest (physics: the steady state is hydrostatic, so the reference gap is exact). The quick form checks
    the fluid's residual speed only in the report (docs/validation.md: spurious currents next to the sphere
    of ~1% of the settling speed persist at a/dx = 4)."""
    p = SETTLE
    if quick:
        res, box, s0 = p["res_quick"], p["box_quick"], p["s0_quick"]
    else:
        res, box, s0 = p["res"], p["box"], p["s0"]
    U = p["U_quick"] if quick else p["U"]
    d, F = settle_scene(res, box, s0, U, p["ma"], p["tau"], closed=not quick)
    scene = load_scene(d, overrides)
    t0 = time.perf_counter()
    sim = Simulation(scene, comm)
    sim.initialise()
    s = sim.spheres
    s_eq = equilibrium_gap(F, scene.repulsion.force, scene.repulsion.tau, scene.repulsion.cut)
    v_settle = U
    rest_time = box[2] ** 2 / 1.0  # viscous time of the box, after the sphere has stopped
    stopped_at = None
    min_gap, inside, depth = np.inf, 0, 0.0

    def sample(sim):
        nonlocal min_gap, inside, depth, stopped_at
        gap = s.centre[0, 2] - 1.0
        min_gap = min(min_gap, gap)
        if sim.step_count % 20 == 0:
            n_in, d_in = _fluid_inside(sim, box)
            inside, depth = max(inside, n_in), max(depth, d_in)
        if stopped_at is None and abs(s.velocity[0, 2]) < 1e-3 * v_settle and gap < 2 * s_eq:
            stopped_at = sim.t

    def at_rest(sim):  # the sphere stopped and the box had 0.3 of its viscous time to come to rest
        return stopped_at is not None and sim.t > stopped_at + 0.3 * rest_time

    advance_guarded(sim, 40.0 / v_settle, until=at_rest, each=sample)
    fl = sim.fluid_mask()
    speed = np.linalg.norm(sim.p["v"][fl], axis=1)
    vmax = sim.decomp.max(float(speed.max()) if fl.any() else 0.0)
    sums = sim.decomp.sum(np.array([float((speed**2).sum()), float(fl.sum())]))
    vrms = math.sqrt(sums[0] / sums[1])
    gap = s.centre[0, 2] - 1.0
    err = abs(gap / s_eq - 1)
    params = {"Re": p["U"], "Ma": p["ma"], "resolution": f"a/dx = {res}",
              "box": f"{box} " + ("z-channel" if quick else "closed"),
              "repulsion": f"F_rep = net weight, tau = {p['tau']}",
              "reference": "Eq. 9 balancing the net weight"}
    extra = {"gap": gap, "gap_ref": s_eq, "min_gap": min_gap, "fluid_inside": inside,
             "fluid_inside_depth_dx": depth,
             "fluid_speed_over_settling": vmax / v_settle, "fluid_rms_over_settling": vrms / v_settle,
             "stopped_at": stopped_at, "fluid_at_rest": bool(vmax <= p["rest_tol"] * v_settle)}
    checks = inside == 0 and stopped_at is not None and (quick or extra["fluid_at_rest"])
    return case_result(case, "|gap/gap_eq - 1| at rest", err, p["tol_quick"] if quick else p["tol"], sim, t0,
                       params, extra, checks)


def _fluid_inside(sim, box):
    """Fluid particles inside a sphere (r < a) or beyond a wall plane, over all ranks, and the deepest of
    them in units of dx (0 if none)."""
    x = sim.p["x"][sim.fluid_mask()]
    walled = ~np.asarray(sim.scene.periodic)
    depth = np.zeros(len(x))
    for k in np.flatnonzero(walled):
        depth = np.maximum(depth, np.maximum(-x[:, k], x[:, k] - box[k]))
    s = sim.spheres
    for k in range(s.n):
        depth = np.maximum(depth, s.radius[k] - np.linalg.norm(x - s.centre[k], axis=1))
    bad = depth > 0
    deepest = sim.decomp.max(float(depth.max()) if len(depth) else 0.0)
    return sim.decomp.sum_int(int(bad.sum())), max(deepest, 0.0) / sim.dx


# --- pair-shear-newtonian ---------------------------------------------------------------------------------

# Ma = 0.2 of the wall speed (0.02 of the spheres' relative speed gamma * offset), so that the sound limit
# does not bind far below the viscous one. The quick form (strain 8) is a smoke run: the spheres close at
# gamma * offset = 0.5 a per unit strain from 10 a apart and turn at |X| ~ 5.6 a (docs/validation.md), so
# it never reaches the outgoing |X| = 0.8 X0 that the symmetry is measured at: no bound applies
PAIR_SHEAR = dict(res=4, box=(20.0, 6.0, 10.0), offset=0.5, gamma=1.0, re=0.2, ma=0.2, strain=40.0,
                  tol=0.02, tol_quick=SMOKE)


def pair_shear_scene(res, box, offset, gamma=1.0, re=0.1, ma=0.05, strain=40.0):
    """Two free spheres in Newtonian Couette shear (walls normal to z at -+V along x, gamma = 2V/Lz), at
    x1 = 5a and x2 = 15a with z offset ``offset`` a about mid-gap (sphere 1 above, so they approach), as
    the paper's Fig. 5 set-up; Re = gamma a^2/nu."""
    Lx, Ly, Lz = box
    V = 0.5 * gamma * Lz
    eta = gamma / re
    zc = 0.5 * Lz
    return {"name": "pair-shear-newtonian", "domain": {"size": [Lx, Ly, Lz], "dx": 1.0 / res},
            "fluid": _fluid(eta, V / ma),
            "walls": {"normal": "z", "velocity_low": [-V, 0, 0], "velocity_high": [V, 0, 0]},
            "spheres": [{"centre": [5.0, 0.5 * Ly, zc + 0.5 * offset], "radius": 1.0},
                        {"centre": [15.0, 0.5 * Ly, zc - 0.5 * offset], "radius": 1.0}],
            "time": {"t_end": strain / gamma}}


def fore_aft_asymmetry(path, x_match):
    """Fore-aft asymmetry of a two-sphere shear trajectory ``path`` (rows t, X, Z: the minimum-image
    separation along the flow and the gradient offset). Stokes flow is reversible, so with the turning
    point at the smallest |X|: a passing trajectory (X changes sign) satisfies Z_out(-X) = Z_in(X), a
    swapping one (the spheres exchange streamlines and turn back, Z changes sign) Z_out(X) = -Z_in(X).
    Returns (kind, |Z_out - sigma Z_in| at |X| = x_match, Z_in, Z_out); None for Z_out if the outgoing branch
    has not reached x_match."""
    _, X, Z = np.asarray(path, dtype=float).T
    k = int(np.argmin(np.abs(X)))
    flips = np.flatnonzero((np.sign(X[:-1]) != np.sign(X[1:])) & (np.abs(X[:-1]) < 0.25 * abs(X[0])))
    passing = bool(len(flips))  # X changes sign near contact (not at the half box, the minimum image's jump)
    sigma = 1.0 if passing else -1.0

    def z_at(branch):  # the crossing nearest the turning point
        return crossing(np.abs(X[branch]), Z[branch], x_match, last=branch.start != k)

    z_in, z_out = z_at(slice(0, k + 1)), z_at(slice(k, len(X)))
    err = None if z_in is None or z_out is None else abs(z_out - sigma * z_in)
    return ("passing" if passing else "swapping"), err, z_in, z_out


#: |X| / a at which a reversal run's return is compared with its way in (`return_offsets`)
RETURN_XS = (9.5, 8.0, 6.0, 4.0, 3.0, 2.0, 1.5, 1.0, 0.5)


def return_offsets(path, t_rev, length, xs=RETURN_XS):
    """A reversal run's Z on the way back minus Z on the way in at equal X (the path's rows t, X, Z; X of the
    way back followed continuously over the box ``length`` along x, so past half the box it is not imaged):
    {x: Z_back(x) - Z_in(x)} for each x both branches reach. Stokes flow retraces its path: every entry 0."""
    t, X, Z = np.asarray(path, dtype=float).T
    back = t > t_rev
    Xb = X[back].copy()
    for j in range(1, len(Xb)):  # undo the minimum image's jump at half the box
        Xb[j] = unwrapped(Xb[j - 1], X[back][j - 1], X[back][j], length)

    out = {}
    for x in xs:
        zi, zb = crossing(X[~back], Z[~back], x), crossing(Xb, Z[back], x)
        if zi is not None and zb is not None:
            out[x] = zb - zi
    return out


def _pair_shear(case, comm, quick, overrides):
    """Two spheres meeting in Newtonian shear: Stokes flow is reversible, so the trajectory is fore-aft
    symmetric (Batchelor & Green 1972, physics.md 8.7). The measure compares the offsets at |X| = 0.8 of
    the start separation before and after the turning point (`fore_aft_asymmetry`: passing or swapping);
    also reports the final minus initial offset and the minimum gap."""
    p = PAIR_SHEAR
    strain = 8.0 if quick else p["strain"]
    d = pair_shear_scene(p["res"], p["box"], p["offset"], p["gamma"], p["re"], p["ma"], strain)
    scene = load_scene(d, overrides)
    t0 = time.perf_counter()
    sim = Simulation(scene, comm)
    from .sphere_cases import start_linear_shear

    start_linear_shear(sim, p["gamma"], scene.domain.size[2])
    sim.initialise()
    s = sim.spheres
    dz0 = s.centre[1, 2] - s.centre[0, 2]
    min_gap, path = np.inf, []
    x0 = abs(pair_separation(s)[0])

    def sample(sim):
        nonlocal min_gap
        X, Z, r = pair_separation(s)
        min_gap = min(min_gap, r - 2.0)
        if sim.step_count % 20 == 0:
            path.append((sim.t, X, Z))

    advance_guarded(sim, scene.time.t_end, each=sample)
    dz1 = s.centre[1, 2] - s.centre[0, 2]
    kind, err, z_in, z_out = fore_aft_asymmetry(path, 0.8 * x0)
    params = {"Re": p["re"], "Ma": p["ma"], "resolution": f"a/dx = {1.0 / scene.domain.dx:.3g}",
              "box": f"{p['box']}",
              "strain": strain, "reference": "fore-aft symmetry of Stokes flow (reversibility)"}
    extra = {"trajectory": kind, "offset_in": z_in, "offset_out": z_out, "offset_initial": float(dz0),
             "offset_final": float(dz1), "final_minus_initial": float(abs(dz1 - dz0)), "min_gap": min_gap,
             "path": path}
    return case_result(case, "fore-aft asymmetry of the offset / a", math.inf if err is None else err,
                       p["tol_quick"] if quick else p["tol"], sim, t0, params, extra)


# --- pair-le-newtonian -----------------------------------------------------------------------------------

# Two free spheres in Lees-Edwards shear (no walls, so no wall-induced swapping; issue 29): box 20a x 10a x
# 10a, Re = gamma a^2/nu = 0.05 (reversal is irreversible at O(Re)), Ma 0.1 of the images' speed gamma L_z/2,
# starting at X = -+5 a with gradient offsets 0.8 a (passes) and 0.2 a (comes within ~0.1 a). Each run
# stops once the outgoing branch is past the measuring point |X| = 0.8 X0 (strain cap `strain`).
PAIR_LE = dict(res=4, box=(20.0, 10.0, 10.0), offsets=(0.8, 0.2), re=0.05, ma=0.1, strain=150.0, tol=0.02,
               res_quick=2, strain_quick=0.1, tol_quick=SMOKE)


def pair_le_scene(res, offset, box=PAIR_LE["box"], re=PAIR_LE["re"], ma=PAIR_LE["ma"], strain=150.0):
    """Two equal free spheres (a = 1) under Lees-Edwards shear at rate 1 (flow x, gradient z) in a periodic
    ``box``, at x = L_x/2 -+ 5 and z = L_z/2 +- offset/2 (the upper one behind, so they approach), started on
    the linear profile (`Shear.start`); Re = 1/nu."""
    Lx, Ly, Lz = box
    return {"name": "pair-le-newtonian", "domain": {"size": [Lx, Ly, Lz], "dx": 1.0 / res},
            "fluid": _fluid(1.0 / re, 0.5 * Lz / ma), "shear": {"rate": 1.0},
            "spheres": [{"centre": [0.5 * Lx - 5.0, 0.5 * Ly, 0.5 * Lz + 0.5 * offset], "radius": 1.0},
                        {"centre": [0.5 * Lx + 5.0, 0.5 * Ly, 0.5 * Lz - 0.5 * offset], "radius": 1.0}],
            "time": {"t_end": strain}}


def pair_separation(s):
    """The minimum-image separation (X, Z) of sphere 1 from sphere 0 (`geometry.minimum_image`: across a
    sheared boundary with the offset) and its length."""
    d = minimum_image(s.centre[1] - s.centre[0], s.box_length, s.periodic, s.offset)
    return float(d[0]), float(d[2]), float(np.linalg.norm(d))


def unwrapped(prev_unwrapped, prev_raw, raw, length):
    """The next value of a minimum-image coordinate followed continuously (its step wrapped into
    [-length/2, length/2]): a pair that ends past half the box is not imaged back to the far side."""
    step = raw - prev_raw
    return prev_unwrapped + step - length * round(step / length)


def pair_le_run(comm, res, offset, strain=PAIR_LE["strain"], overrides=(), every=10, reverse=False,
                re=PAIR_LE["re"]):
    """One Lees-Edwards pair trajectory: rows (t, X, Z) every ``every`` steps until the outgoing branch has
    passed |X| = 0.85 X0 (or ``strain``), and its `fore_aft_asymmetry` at 0.8 X0; (dict, sim). With
    ``reverse``, the shear and every velocity are reversed (`Simulation.reverse_shear`) when the pair is
    aligned in the gradient direction (X changes sign near contact) and the run goes on as long again: the
    pair must come back to its start (``return_error``: |(X, Z) - (X0, Z0)| / a). ``re``: the Reynolds
    number gamma a^2 / nu (the case's 0.05; lower values test whether a shift is inertial)."""
    d = pair_le_scene(res, offset, re=re, strain=strain)
    scene = load_scene(d, overrides)
    sim = Simulation(scene, comm)
    sim.initialise()
    s = sim.spheres
    x0, z0, _ = pair_separation(s)
    x0 = x_start = abs(x0)  # they start half a box apart (X = -+L_x/2 alike): the approach has X > 0
    path, min_gap, turned, t_rev = [], np.inf, False, None
    X_prev = X_far = x_start  # X_far: X followed continuously (the return error's)
    Lx = scene.domain.size[0]

    def sample(sim):
        nonlocal min_gap, turned, t_rev, X_prev, X_far
        X, Z, r = pair_separation(s)
        X_far = unwrapped(X_far, X_prev, X, Lx)
        min_gap = min(min_gap, r - 2.0)
        if sim.step_count % every == 0:
            path.append((sim.t, X, Z))
        turned = turned or abs(X) < 0.5 * x0
        if reverse and t_rev is None and turned and np.sign(X) != np.sign(X_prev):
            t_rev = sim.t
            sim.reverse_shear()
        X_prev = X

    def ended(sim):  # back as long as it went (reversed), or the outgoing branch past 0.85 X0
        if t_rev is not None:
            return sim.t >= 2 * t_rev - 0.5 * sim.dt
        return turned and abs(X_prev) > 0.85 * x0

    advance_guarded(sim, scene.time.t_end, until=ended, each=sample)
    path.append((sim.t, *pair_separation(s)[:2]))
    X, Z, _ = pair_separation(s)
    back = {"t_reversed": t_rev, "return_error": math.hypot(X_far - x_start, Z - z0) if t_rev else None,
            "X_end": X, "X_end_unwrapped": X_far, "Z_end": Z}
    if reverse:
        kind, err, z_in, z_out = "reversed", None, None, None
        if t_rev is not None:
            back["return_offsets"] = {str(x): v for x, v in return_offsets(path, t_rev, Lx).items()}
    else:
        kind, err, z_in, z_out = fore_aft_asymmetry(path, 0.8 * x0)
    out = {"res": res, "offset": offset, "box": list(scene.domain.size),
           "Re": scene.fluid.rho * 1.0 / scene.fluid.eta,
           "torques": scene.lubrication.torques, "strain": sim.t, "steps": sim.step_count,
           "trajectory": kind, "asymmetry": err, "offset_in": z_in, "offset_out": z_out,
           "offset_initial": z0, "offset_final": path[-1][2], "min_gap": min_gap, **back,
           "path": path[:: max(1, len(path) // 400)]}
    return out, sim


def _pair_le(case, comm, quick, overrides):
    """Two spheres passing in unbounded (Lees-Edwards) Newtonian shear at Re 0.05: Stokes flow is reversible,
    so the trajectory is fore-aft symmetric (Batchelor & Green 1972, physics.md 8.7); the error is the
    largest `fore_aft_asymmetry` over the two offsets. The quick form (a/dx 2, strain 0.1) runs the code path
    only."""
    p = PAIR_LE
    t0 = time.perf_counter()
    res, strain = (p["res_quick"], p["strain_quick"]) if quick else (p["res"], p["strain"])
    runs, sim = [], None
    for off in p["offsets"]:
        row, sim = pair_le_run(comm, res, off, strain, overrides)
        runs.append({k: v for k, v in row.items() if k != "path"} | {"path": row["path"]})
    errs = [r["asymmetry"] for r in runs]
    worst = math.inf if any(e is None for e in errs) else max(errs)
    params = {"Re": p["re"], "Ma": p["ma"], "resolution": f"a/dx = {res}", "box": f"{p['box']}",
              "offsets": f"{p['offsets']}", "reference": "fore-aft symmetry of Stokes flow (reversibility)"}
    return case_result(case, "fore-aft asymmetry of the offset / a", worst,
                       p["tol_quick"] if quick else p["tol"], sim, t0, params, {"runs": runs})


# --- stiff cases -----------------------------------------------------------------------------------------

def stiff_scene(kind, res=4, box=6.0, U=0.05, ma=0.05):
    """Two spheres in a periodic box, driven together from s = 0.05 a: ``repulsion`` (F_rep = 100, tau = 1000,
    100 times the squeeze force: they close to the range 5/tau = 0.005 a and stop there), ``push`` (100 times
    the squeeze force, no repulsion) or ``close`` (started at s = 2 s_min, the squeeze force)."""
    factor = 1.0 if kind == "close" else 100.0
    s0 = 2e-5 if kind == "close" else 0.05
    d, F = squeeze_scene(res, box, s0=s0, U=U, ma=ma, force_factor=factor)
    d["name"] = f"stiff-{kind}"
    if kind == "repulsion":
        d["repulsion"] = {"force": 100.0, "tau": 1000.0}
    return d, F


def stiff_run(kind, comm, steps=200, overrides=()):
    """Run a stiff case; returns its record: smallest gap, NaN, momentum drift, sweeps, sub-steps, dt."""
    d, _ = stiff_scene(kind)
    scene = load_scene(d, overrides)
    sim = Simulation(scene, comm)
    sim.initialise()
    s = sim.spheres
    sr = next(t for t in sim.terms if hasattr(t, "sweeps"))

    def momentum():
        fl = sim.fluid_mask()
        return sim.decomp.sum(sim.mass * sim.p["v"][fl].sum(axis=0)) + s.mass @ s.velocity

    def magnitude():  # sum of m |v| over fluid and spheres: the scale of the momentum round-off
        fl = sim.fluid_mask()
        m_v = sim.decomp.sum(np.array([sim.mass * float(np.abs(sim.p["v"][fl]).sum())]))[0]
        return float(m_v + s.mass @ np.abs(s.velocity).sum(axis=1))

    p0 = momentum()
    scale = magnitude() + 1e-300
    min_gap, max_sub, max_sweeps, finite = np.inf, 1, 1, True

    def sample(sim):
        nonlocal min_gap, max_sub, max_sweeps, finite, scale
        min_gap = min(min_gap, float(np.linalg.norm(s.centre[1] - s.centre[0]) - 2.0), sr.take_min_gap())
        max_sub = max(max_sub, sr.substeps_last)
        max_sweeps = max(max_sweeps, sr.sweeps)
        finite &= bool(np.all(np.isfinite(s.velocity)) and np.all(np.isfinite(sim.p["v"])))
        scale = max(scale, magnitude())

    advance_guarded(sim, steps=steps, each=sample)
    drift = float(np.abs(momentum() - p0).max())
    return {"kind": kind, "min_gap": min_gap, "finite": finite, "momentum_drift": drift / scale,
            "max_substeps": max_sub, "max_sweeps": max_sweeps, "dt": sim.dt, "dt_limit": sim.dt_binding(),
            "steps": sim.step_count}, sim


STIFF_TOL = 1e-10  # relative momentum drift: round-off


def _stiff(case, comm, quick, overrides):
    """Stiff short-range cells: each must keep s > 0, stay finite and conserve the total momentum (fluid
    and spheres: every force is internal) to round-off; dt stays the SPH one (the splitting's point)."""
    t0 = time.perf_counter()
    rows = []
    for kind in ("repulsion", "push", "close"):
        row, sim = stiff_run(kind, comm, 60 if quick else 400, overrides)
        rows.append(row)
    ok = all(r["min_gap"] > 0 and r["finite"] and r["dt_limit"] != "acceleration" for r in rows)
    worst = max(r["momentum_drift"] for r in rows)
    params = {"resolution": "a/dx = 4", "box": "6a periodic",
              "cases": "F_rep = 100 tau = 1000; 100x squeeze force; start at s = 2 s_min",
              "reference": "s > 0, momentum conservation (exact)"}
    # every force is internal: the drift is round-off however many steps, so both forms take 1e-10
    return case_result(case, "max relative total-momentum drift", worst, STIFF_TOL, sim, t0, params,
                       {"runs": rows}, checks=ok)


def _case(name, func, **kw):
    return lambda comm, quick, overrides: func(name, comm, quick, overrides, **kw)


SHORTRANGE_CASES = {
    "squeeze-pair": _case("squeeze-pair", _squeeze),
    "squeeze-wall": _case("squeeze-wall", _squeeze, wall=True),
    "slide-wall": _case("slide-wall", _slide),
    "roll-wall": _case("roll-wall", _slide, spin=1.0),
    "settle-floor": _case("settle-floor", _settle),
    "stiff-short-range": _case("stiff-short-range", _stiff),
    "pair-shear-newtonian": _case("pair-shear-newtonian", _pair_shear),
    "pair-le-newtonian": _case("pair-le-newtonian", _pair_le),
}
