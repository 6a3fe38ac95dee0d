"""Calibrate the lubrication corrections on what SPH resolves (issue 28, part 3): normal and tangential.

``measure``: two spheres (``--geometry pair``) or a sphere and the floor of a z-channel (``wall``) are moved
along the exact quasi-steady squeeze trajectory of a constant force F (prescribed motion, U(s) =
F / (6 pi eta a lambda(s)), physics.md 8.5) with lubrication off, and the SPH force on them (Eq. 7) is
recorded; ``--speed`` scales F (and so U at every gap), so two speeds separate the resistance R_SPH from a
velocity-independent residue. One JSON row per run: R_SPH(s) = F_SPH / (6 pi eta a U) and the exact
lambda(s) at the gaps of ``GRID`` (s/dx), with the conditions (a/dx, Ma, P0 a/(eta U)).

``fit``: from measured rows (a/dx 4 and 5 at speed 1), per geometry, the effective cut-off sigma(s/dx) at
which the shifted law completes SPH exactly, R_SPH(s) + f(s; sigma) / (6 pi eta a) = lambda(s), averaged
over the resolutions; written to sphve/data/lubrication.json (`sphve.bodies.calibration` reads it). With
two speeds of one resolution it also prints the gates: R_SPH(U/2)/R_SPH(U) and the residue F_0/F.
``--geometry slide`` rows (a sphere sliding along the floor without rotating, one gap per run) give with
``fit --slide`` the tangential table sigma_t(s/dx) (`fit_slide`); ``--geometry slide-pair`` (two spheres
sliding past each other) checks that table on a pair against Jeffrey & Onishi's Y^A (``check-pair``).

    NUMBA_NUM_THREADS=1 mpiexec.openmpi -n 2 .venv/bin/python \\
        scripts/studies/lubrication_calibration.py measure \\
        --geometry pair --res 4 [--speed 0.5] [--box 8] [--s0 1.5] >> docs/data/lubrication-calibration.jsonl
    NUMBA_NUM_THREADS=1 mpiexec.openmpi -n 2 .venv/bin/python \\
        scripts/studies/lubrication_calibration.py measure \\
        --geometry slide --res 4 --gap 0.2 --box 10 --t-end 16 >> docs/data/lubrication-slide.jsonl
    .venv/bin/python scripts/studies/lubrication_calibration.py fit docs/data/lubrication-calibration.jsonl \\
        --slide docs/data/lubrication-slide.jsonl [--write]
    NUMBA_NUM_THREADS=1 mpiexec.openmpi -n 2 .venv/bin/python \\
        scripts/studies/lubrication_calibration.py measure \\
        --geometry slide-pair --res 4 --gap 0.2 --box 10 --t-end 16 >> docs/data/lubrication-slide-pair.jsonl
    .venv/bin/python scripts/studies/lubrication_calibration.py check-pair \\
        docs/data/lubrication-slide-pair.jsonl
"""

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

#: Gaps s/dx of the table: dense where SPH stops resolving the gap (below ~1 dx), to 2.5 dx where the
#: correction has tapered to zero.
GRID = (0.02, 0.04, 0.06, 0.08, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5)
#: The gaps (s/dx) between which every calibrated correction is tapered to zero (`physics.shortrange.taper`).
TAPER_DX = (2.0, 2.5)
S_MIN = 0.01  # the trajectory ends at s = 0.01 a (the smallest validation gap)
DATA = Path(__file__).resolve().parents[2] / "sphve" / "data" / "lubrication.json"


def exact_factor(gap, wall):
    """lambda(s): the exact resistance over 6 pi eta a U (Brenner 1961 wall; the free mid-plane pair)."""
    from sphve.validation import analytic

    return analytic.squeeze_wall_factor(1.0 + gap) if wall else analytic.squeeze_pair_factor(1.0 + 0.5 * gap)


def measure(args):
    from mpi4py import MPI

    from sphve.core.simulation import Simulation
    from sphve.run import smoke
    from sphve.scene import load_scene
    from sphve.validation.shortrange_cases import prescribed_squeeze_scene

    wall = args.geometry == "wall"
    d, F = prescribed_squeeze_scene(args.res, args.box, args.s0, wall, args.speed, args.cs, args.rho0)
    scene = load_scene(d)
    sim = Simulation(scene, MPI.COMM_WORLD)
    s = sim.spheres
    eta = scene.fluid.eta
    dx = scene.domain.dx

    def gap_now():
        return float(s.centre[0, 2] - 1.0) if wall else float(np.linalg.norm(s.centre[1] - s.centre[0]) - 2.0)

    def set_speed(gap):
        u = F / (6 * math.pi * eta * exact_factor(gap, wall))
        if wall:
            s.velocity[0] = [0.0, 0.0, -u]
        else:
            s.velocity[0] = [u, 0.0, 0.0]
            s.velocity[1] = [-u, 0.0, 0.0]
        return u

    rows = []
    sim.initialise()
    gap = gap_now()
    while gap > S_MIN and not smoke.reached(sim):  # (a SPHVE_SMOKE run stops at its cap)
        u = set_speed(gap)
        sim.step()
        gap = gap_now()
        # the SPH force resisting the approach (on the sphere moving +x, or down to the floor)
        f = s.force[0, 2] if wall else 0.5 * (-s.force[0, 0] + s.force[1, 0])
        rows.append((gap, set_speed(gap) if gap > 0 else u, f))
    rows = np.array(rows)
    order = np.argsort(rows[:, 0])
    sg, su, sf = rows[order, 0], rows[order, 1], rows[order, 2]
    p0 = scene.fluid.c_s**2 * (scene.fluid.rho - scene.fluid.rho0)
    u_scale = F / (6 * math.pi * eta)
    out = {"geometry": args.geometry, "res": args.res, "box": args.box, "s0": args.s0, "speed": args.speed,
           "c_s": scene.fluid.c_s, "rho0": scene.fluid.rho0, "F": F, "U": u_scale,
           "Ma": u_scale / scene.fluid.c_s, "P0_a_over_eta_U": p0 / (eta * u_scale),
           "steps": sim.step_count, "n_particles": sim.n_total(), "ranks": sim.decomp.size, "gaps": []}
    for g in GRID:
        gap = g * dx
        if gap < sg[0] or gap > sg[-1]:
            continue
        f_sph = float(np.interp(np.log(gap), np.log(sg), sf))
        u = float(np.interp(np.log(gap), np.log(sg), su))
        out["gaps"].append({"s_dx": g, "s_a": gap, "U": u, "F_sph": f_sph,
                            "R_sph": f_sph / (6 * math.pi * eta * u), "lambda": exact_factor(gap, wall)})
    if MPI.COMM_WORLD.rank == 0:
        print(json.dumps(out), flush=True)


def measure_slide(args):
    """Steady SPH force and torque on the sphere sliding along the floor at one gap
    (`shortrange_cases.slide_run`): one JSON row."""
    from mpi4py import MPI

    from sphve.validation import analytic
    from sphve.validation.shortrange_cases import slide_run

    pair = args.geometry == "slide-pair"
    out, sim = slide_run(MPI.COMM_WORLD, args.res, args.box, args.height, args.gap, args.t_end, args.speed,
                         pair=pair, spin=args.spin)
    # each reference where it is checked (`analytic`): the pair's table 0.05-1 a, the wall's series to 0.6 a
    exact, (lo, hi) = ((analytic.sliding_pair_force, (0.05, 1.0)) if pair
                       else (analytic.sliding_wall_force, (0.0, 0.6)))
    ok = lo <= args.gap <= hi and not args.spin  # a rolling row's reference is `wall_resistance`'s
    out = {"geometry": args.geometry, **out, "F_exact": exact(args.gap) if ok else None,
           "n_particles": sim.n_total(), "ranks": sim.decomp.size}
    if MPI.COMM_WORLD.rank == 0:
        print(json.dumps(out), flush=True)


def shifted(s, sigma, wall):
    """The shifted normal law f(s; sigma) over 6 pi eta a U (a = 1; `physics.shortrange`): on the relative
    speed 2U of a pair, on U for a wall."""
    if s >= sigma:
        return 0.0
    if wall:
        return (1.0 / s - 1.0 / sigma) + 0.2 * math.log(sigma / s)
    return 2.0 * (0.25 * (1.0 / s - 1.0 / sigma) + 0.225 * math.log(sigma / s))


def effective_cutoff(s, deficit, wall):
    """The sigma >= s with shifted(s, sigma) = deficit (bisection in log sigma); s where the deficit <= 0."""
    if deficit <= 0.0:
        return s
    lo, hi = s, s * 1e6
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        if shifted(s, mid, wall) < deficit:
            lo = mid
        else:
            hi = mid
    return math.sqrt(lo * hi)


def box_factors(rows, box, big):
    """F_inf/F_box of the sliding sphere at each (res, gap) measured in both periodic boxes (box, big):
    the periodic images enter as 1/L^2 (the mean flow a square array drags, docs/validation.md)."""
    from sphve.validation.shortrange_cases import extrapolate_box

    out = {}
    for r in rows:
        if r["box"] != box:
            continue
        b = next((q for q in rows
                  if q["box"] == big and q["res"] == r["res"] and q["gap_a"] == r["gap_a"]), None)
        if b is not None:
            out[(r["res"], r["gap_a"])] = extrapolate_box(r["F_sph"], b["F_sph"], box, big) / r["F_sph"]
    return out


def fit_slide(rows, box=10.0, big=20.0):
    """The tangential table sigma_t(s/dx): where SPH (box-extrapolated) plus (8/15) ln(sigma_t/s) equals
    Goldman-Cox-Brenner's F*_t (the Chaoui-Feuillebois series, `analytic.sliding_wall_force`), from the
    sliding rows of the production box at a/dx 4 and 5; the box factor at a gap is interpolated linearly in
    s between the gaps where both boxes were measured (held beyond them)."""
    from sphve.validation import analytic

    half = [r for r in rows if r["speed"] == 0.5]
    rows = [r for r in rows if r["speed"] == 1.0]
    factors = box_factors(rows, box, big)
    fg = sorted({g for _, g in factors})
    fm = [float(np.mean([v for (_, g2), v in factors.items() if g2 == g])) for g in fg]

    def m_at(gap):
        return float(np.interp(gap, fg, fm))

    sig = {}
    for r in rows:
        if r["box"] != box or r["res"] not in (4, 5) or r["gap_a"] > 0.6:
            continue
        deficit = analytic.sliding_wall_force(r["gap_a"]) - m_at(r["gap_a"]) * r["F_sph"]
        sigma = r["gap_a"] * math.exp(15.0 / 8.0 * deficit) if deficit > 0 else r["gap_a"]
        sig.setdefault(round(r["s_dx"], 6), []).append(sigma * r["res"])
    grid = sorted(sig)
    first = next(r for r in rows if r["box"] == box)
    cond = {"geometry": "slide", "Ma": round(first["Ma"], 6),
            "P0_a_over_eta_U": round(first["P0_a_over_eta_U"], 4),
            "resolutions": sorted({r["res"] for r in rows if r["box"] == box and r["res"] in (4, 5)}),
            "box_factor_gaps_a": fg, "box_factors": fm,
            "s_dx": grid, "sigma_dx": [float(np.mean(sig[g])) for g in grid],
            "spread_dx": [float(np.ptp(sig[g])) for g in grid]}
    print(json.dumps(cond))
    for r in sorted((r for r in rows if r["box"] == box), key=lambda r: (r["res"], r["gap_a"])):
        if r["gap_a"] <= 0.6:
            print(json.dumps({"check": "slide", **slide_check(r, cond, m_at(r["gap_a"]))}))
    for h in half:  # the speed gates: F = R U + F_0 from the two speeds at one gap (same box; the run time
        # of the speed-1 row may differ: the force moves by < 0.5% between the last two fifths)
        key = (h["res"], h["box"], h["gap_a"])
        a = next((r for r in rows if (r["res"], r["box"], r["gap_a"]) == key), None)
        if a is not None:
            print(json.dumps({"gate": "slide", "res": h["res"], "gap_a": h["gap_a"],
                              "R_half_over_R": h["F_sph"] / a["F_sph"],
                              "residue_over_F": (h["F_sph"] - a["F_sph"]) / a["F_sph"]}))
    return cond


def tangential_coef(cond, dx):
    """Short-range coefficients with only the fitted tangential law of ``cond`` at spacing ``dx`` (the normal
    table ends below every gap: no normal force)."""
    from sphve.physics.shortrange import ShortRangeCoef

    tiny = np.array([1e-9, 2e-9])
    return ShortRangeCoef(eta=1.0, cut_n=0.0, cut_t=0.0, s_min=1e-5, lub_walls=True, rep_force=0.0, tau=1.0,
                          rep_cut=5.0, rep_s_min=1e-6, rep_walls=False, calibrated=True, pair_s=tiny,
                          pair_sig=tiny, wall_s=tiny, wall_sig=tiny, taper0=TAPER_DX[0] * dx,
                          taper1=TAPER_DX[1] * dx, tan_s=np.asarray(cond["s_dx"]) * dx,
                          tan_sig=np.asarray(cond["sigma_dx"]) * dx)


def slide_check(row, cond, m):
    """One sliding row completed by the fitted tangential law (`physics.shortrange.lubrication_wall` with the
    table at the row's dx): the box-corrected SPH force plus the lubrication, against GCB."""
    from sphve.physics.shortrange import lubrication_wall
    from sphve.validation import analytic

    k = tangential_coef(cond, 1.0 / row["res"])
    f_lub = -lubrication_wall(row["gap_a"], 1.0, k)[1] / (6 * math.pi)
    f = m * row["F_sph"] + f_lub
    f_ref = analytic.sliding_wall_force(row["gap_a"])
    return {"res": row["res"], "gap_a": row["gap_a"], "s_dx": row["s_dx"], "share": m * row["F_sph"] / f_ref,
            "F_lub": f_lub, "error": f / f_ref - 1, "T_sph": row["T_sph"]}


def check_pair(args):
    """The tangential table (the slide condition of the written table) on a pair: each ``slide-pair`` row's
    SPH force plus the pair's tangential lubrication on the relative speed 2U
    (`physics.shortrange.lubrication_sphere`) against Jeffrey & Onishi's Y11A - Y12A; no box correction (the
    rows of two boxes at one gap show its size)."""
    from sphve.physics.shortrange import lubrication_sphere
    from sphve.validation import analytic

    cond = next(c for c in json.loads(DATA.read_text())["conditions"] if c["geometry"] == "slide")
    for r in (json.loads(x) for x in open(args.rows) if x.strip()):
        k = tangential_coef(cond, 1.0 / r["res"])
        f_lub = -2.0 * lubrication_sphere(r["gap_a"], 1.0, 1.0, k)[1] / (6 * math.pi)
        f_ref = analytic.sliding_pair_force(r["gap_a"])
        print(json.dumps({"check": "slide-pair", "res": r["res"], "box": r["box"], "gap_a": r["gap_a"],
                          "s_dx": r["s_dx"], "F_sph": r["F_sph"], "F_lub": f_lub, "F": r["F_sph"] + f_lub,
                          "F_ref": f_ref, "share": r["F_sph"] / f_ref,
                          "error": (r["F_sph"] + f_lub) / f_ref - 1,
                          "drift": r["F_sph"] / r["F_sph_prev"] - 1, "T_sph": r["T_sph"]}))


def roll_check(slide, roll, cond, big=20.0):
    """Sliding and rolling rows (``measure --geometry slide`` with --spin 0 and 1, a/dx 4, box 10 and where
    measured 20) completed by the tangential law of ``cond``, without and with ``lubrication.torques``
    (`physics.spin_lubrication.mode_forces`), against O'Neill's exact series (`validation.wall_resistance`):
    force F*/(6 pi eta a U) and torque T*/(8 pi eta a^2 U), GCB's convention. The SPH value of each is
    box-extrapolated (1/L^2) where the same row exists at L = ``big``, else the force takes the written
    sliding box factor and the torque none (said in the row)."""
    from sphve.physics.shortrange import lubrication_wall
    from sphve.physics.spin_lubrication import wall_slide_roll
    from sphve.validation.shortrange_cases import extrapolate_box
    from sphve.validation.wall_resistance import wall_resistance

    rows = [dict(r, spin=r.get("spin", 0.0)) for r in slide + roll if r["speed"] == 1.0 and r["res"] == 4]
    out = []
    for r in sorted((r for r in rows if r["box"] == 10.0), key=lambda r: (r["spin"], r["gap_a"])):
        b = next((q for q in rows if q["box"] == big and q["gap_a"] == r["gap_a"] and q["spin"] == r["spin"]),
                 None)
        if b is not None:
            f_sph = extrapolate_box(r["F_sph"], b["F_sph"], r["box"], big)
            t_sph = extrapolate_box(r["T_sph"], b["T_sph"], r["box"], big)
            box = f"extrapolated from {r['box']:g} and {big:g}"
        else:
            f_sph = r["F_sph"] * float(np.interp(r["gap_a"], cond["box_factor_gaps_a"], cond["box_factors"]))
            t_sph = r["T_sph"]
            box = "force: the sliding box factor; torque: none"
        ft, tt, fr, tr = wall_resistance(r["gap_a"])
        spin = r["spin"]
        f_ref, t_ref = -(ft + spin * fr), tt + spin * tr
        k = tangential_coef(cond, 1.0 / r["res"])
        g = lubrication_wall(r["gap_a"], 1.0, k)[1]
        f_off, _ = wall_slide_roll(g, spin, 1.0, torques=False)
        f_on, t_on = wall_slide_roll(g, spin, 1.0)
        row = {"check": "roll" if spin else "slide", "res": r["res"], "gap_a": r["gap_a"], "box": box,
               "F_ref": f_ref, "T_ref": t_ref, "F_sph": f_sph, "T_sph": t_sph,
               "F_drift": r["F_sph"] / r["F_sph_prev"] - 1, "T_drift": r["T_sph"] / r["T_sph_prev"] - 1,
               "off": {"F_err": (f_sph + f_off) / f_ref - 1, "T_err": t_sph / t_ref - 1},
               "torques": {"F_err": (f_sph + f_on) / f_ref - 1, "T_err": (t_sph + t_on) / t_ref - 1}}
        out.append(row)
        print(json.dumps(row))
    return out


def check_roll(args):
    """`roll_check` of the written slide condition."""
    cond = next(c for c in json.loads(DATA.read_text())["conditions"] if c["geometry"] == "slide")
    read = [[json.loads(x) for x in open(f) if x.strip()] for f in (args.slide, args.roll)]
    roll_check(read[0], read[1], cond)


def fit(args):
    rows = [json.loads(line) for line in open(args.rows) if line.strip()]
    source = "scripts/studies/lubrication_calibration.py fit " + args.rows
    source += f" --slide {args.slide}" if args.slide else ""
    table = {"source": source, "grid_s_dx": list(GRID),
             "taper_dx": list(TAPER_DX), "conditions": []}
    # a group: one geometry and fluid; its speed-1 rows set the condition (Ma, P0 a/(eta U)), its speed-1/2
    # rows the gates
    keys = sorted({(r["geometry"], r["c_s"], r["rho0"], r["box"]) for r in rows})
    for geometry, c_s, rho0, box in keys:
        wall = geometry == "wall"
        sel = [r for r in rows
               if (r["geometry"], r["c_s"], r["rho0"], r["box"]) == (geometry, c_s, rho0, box)]
        fitrows = [r for r in sel if r["speed"] == 1.0 and r["res"] in (4, 5)]
        if not fitrows:
            continue
        ma, p0 = round(fitrows[0]["Ma"], 6), round(fitrows[0]["P0_a_over_eta_U"], 4)
        sig = {}
        for r in fitrows:
            dx = 1.0 / r["res"]
            for g in r["gaps"]:
                deficit = g["lambda"] - g["R_sph"]
                sig.setdefault(g["s_dx"], []).append(effective_cutoff(g["s_a"], deficit, wall) / dx)
        grid = [g for g in GRID if g in sig]
        sigma = [float(np.mean(sig[g])) for g in grid]
        spread = [float(np.ptp(sig[g])) for g in grid]
        cond = {"geometry": geometry, "Ma": ma, "P0_a_over_eta_U": p0,
                "resolutions": sorted({r["res"] for r in fitrows}), "s_dx": grid, "sigma_dx": sigma,
                "spread_dx": spread}
        table["conditions"].append(cond)
        print(json.dumps(cond))
        for res in sorted({r["res"] for r in sel}):
            speeds = {r["speed"]: r for r in sel if r["res"] == res}
            if 1.0 in speeds and 0.5 in speeds:
                a, b = speeds[1.0], speeds[0.5]
                gates = []
                for ga in a["gaps"]:
                    gb = next((g for g in b["gaps"] if g["s_dx"] == ga["s_dx"]), None)
                    if gb is None:
                        continue
                    # F = R U + F0 at the two speeds (U_b = U_a / 2 at every gap)
                    r_lin = (ga["F_sph"] - gb["F_sph"]) / (ga["U"] - gb["U"])
                    f0 = ga["F_sph"] - r_lin * ga["U"]
                    gates.append({"s_dx": ga["s_dx"], "R_half_over_R": gb["R_sph"] / ga["R_sph"],
                                  "residue_over_F": f0 / a["F"]})
                print(json.dumps({"geometry": geometry, "res": res, "gates": gates}))
    if args.slide:
        table["conditions"].append(fit_slide([json.loads(x) for x in open(args.slide) if x.strip()]))
    if args.write:
        DATA.write_text(json.dumps(table, indent=1) + "\n")
        print(f"wrote {DATA}", file=sys.stderr)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    m = sub.add_parser("measure", help="one prescribed trajectory: R_SPH at the table's gaps")
    m.add_argument("--geometry", choices=("pair", "wall", "slide", "slide-pair"), default="pair",
                   help="slide: a sphere sliding along the floor at one --gap (the tangential mode); "
                        "slide-pair: two spheres sliding past each other (its check on a pair)")
    m.add_argument("--res", type=int, default=4)
    m.add_argument("--box", type=float, default=8.0)
    m.add_argument("--s0", type=float, default=1.5)
    m.add_argument("--speed", type=float, default=1.0, help="scales the driving force F and so U(s)")
    m.add_argument("--cs", type=float, default=None, help="sound speed (default: the case's, U/Ma)")
    m.add_argument("--rho0", type=float, default=None, help="EOS reference density (default: 0.9 rho)")
    m.add_argument("--gap", type=float, default=0.2, help="slide: the surface gap s/a")
    m.add_argument("--height", type=float, default=10.0, help="slide: the channel height / a")
    m.add_argument("--t-end", type=float, default=20.0, help="slide: run time (a^2/nu units)")
    m.add_argument("--spin", type=float, default=0.0, help="slide: the sphere also turns at spin U/a about y "
                   "(1: rolling without slipping on the floor)")
    f = sub.add_parser("fit", help="the sigma(s/dx) table from measured rows, and the speed gates")
    f.add_argument("rows")
    f.add_argument("--slide", default=None, help="sliding rows (measure --geometry slide): sigma_t")
    f.add_argument("--write", action="store_true", help=f"write the table to {DATA}")
    c = sub.add_parser("check-pair", help="the tangential table on slide-pair rows, against Jeffrey-Onishi")
    c.add_argument("rows")
    r = sub.add_parser("check-roll", help="sliding and rolling rows, with and without lubrication torques, "
                       "against O'Neill's series")
    r.add_argument("slide")
    r.add_argument("roll")
    args = ap.parse_args()
    if args.command == "fit":
        fit(args)
    elif args.command == "check-pair":
        check_pair(args)
    elif args.command == "check-roll":
        check_roll(args)
    elif args.geometry in ("slide", "slide-pair"):
        measure_slide(args)
    else:
        measure(args)


if __name__ == "__main__":
    main()
