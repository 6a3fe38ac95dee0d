"""eta_r and N1 of the suspension-rheology scene against phi at Wi = 0 and Wi = 1 (issue 18's table).

For each phi and Wi the scene runs under Lees-Edwards shear; sigma_zx, N1 and N2 are averaged over the
steady window (Wi = 0: strain 1 to 3; Wi = 1: 3 to 6, after the polymer's start-up) and divided by those
of a fluid-only run of the same fluid, box and resolution (eta_r = sigma_zx / sigma_zx,fluid); each with
the standard error of 5 block averages (``*_error``, in the same units). One JSON
line per run on stdout (rank 0), with its wall time.

    NUMBA_NUM_THREADS=1 mpiexec -n 2 python scripts/studies/suspension_table.py --phi 0.05 0.1 0.2 \
        [--set lubrication.torques=false] > docs/data/suspension-rheology.jsonl

Two such files side by side, run by run (Wi, phi), as a Markdown table:

    python scripts/studies/suspension_table.py --compare BEFORE.jsonl AFTER.jsonl
"""

import argparse
import time

from mpi4py import MPI

from sphve.core.simulation import Simulation
from sphve.run import smoke
from sphve.run.logs import json_line
from sphve.scene import load_scene
from sphve.validation.suspension_cases import mean_stress

WINDOWS = {0.0: (1.0, 2.0), 1.0: (3.0, 3.0)}  # Wi -> (start, length) of the averaging window, in strain


def _fluid(wi):
    return ["fluid.beta=0.0", "fluid.relaxation_time=0.0"] if wi == 0 else \
        ["fluid.beta=0.5", f"fluid.relaxation_time={wi}"]


def run(scene, comm, wi, extra=()):
    start, length = WINDOWS[wi]
    over = _fluid(wi) + [f"time.t_end={start + length}"] + list(extra)
    t0 = time.perf_counter()
    sim = Simulation(load_scene(scene, over), comm)
    sim.initialise()
    return sim, {**mean_stress(sim, start, length, 0.02), "wall_s": round(time.perf_counter() - t0, 1),
                 "steps": sim.step_count, "dt": sim.dt}


def compare_table(before, after):
    """eta_r, N1 and N2 (over the fluid's sigma_zx, with their block errors) of the runs in two row files,
    matched by (Wi, phi asked); the fluid-only rows are left out."""
    import json

    def rows(path):
        with open(path) as f:
            return {(r["Wi"], r["phi_asked"]): r for r in map(json.loads, f) if "phi_asked" in r}

    b, a = rows(before), rows(after)
    out = ["| Wi | phi | spheres | eta_r before | eta_r after | N1 before | N1 after | N2 before "
           "| N2 after |", "|---|---|---|---|---|---|---|---|---|"]

    def pm(r, key, err):
        return f"{r[key]:.3f} +- {r[err]:.3f}" if key == "eta_r" else f"{r[key]:+.3f} +- {r[err]:.3f}"

    for key in sorted(set(b) & set(a)):
        rb, ra = b[key], a[key]
        out.append(f"| {key[0]:g} | {ra['phi']:.4f} | {ra['spheres']} | "
                   f"{pm(rb, 'eta_r', 'eta_r_error')} | {pm(ra, 'eta_r', 'eta_r_error')} | "
                   f"{pm(rb, 'N1_over_fluid_sigma_zx', 'N1_over_fluid_error')} | "
                   f"{pm(ra, 'N1_over_fluid_sigma_zx', 'N1_over_fluid_error')} | "
                   f"{pm(rb, 'N2_over_fluid_sigma_zx', 'N2_over_fluid_error')} | "
                   f"{pm(ra, 'N2_over_fluid_sigma_zx', 'N2_over_fluid_error')} |")
    return "\n".join(out)


def main():
    import sys

    if len(sys.argv) == 4 and sys.argv[1] == "--compare":
        print(compare_table(sys.argv[2], sys.argv[3]))
        return
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--phi", type=float, nargs="+", default=[0.05, 0.1, 0.2])
    ap.add_argument("--wi", type=float, nargs="+", default=[0.0, 1.0])
    ap.add_argument("--set", action="append", default=[], help="scene override key=value for every run, "
                    "the fluid-only references too (repeatable)")
    args = ap.parse_args()
    comm = MPI.COMM_WORLD
    for wi in args.wi:
        # the fluid alone: the suspension scene's fluid, box and lattice (no spheres: phi -> its own row)
        t0 = time.perf_counter()
        try:
            _, ref = run("bulk-shear-newtonian", comm, wi, ["fluid.viscous_form='hu-adams'", *args.set])
        except smoke.SmokeStop as exc:  # the shortened form (SPHVE_SMOKE): one row says so, nothing measured
            if comm.rank == 0:
                print(json_line({"Wi": wi, "phi": 0.0, **smoke.result(exc, t0)}), flush=True)
            continue
        if comm.rank == 0:
            print(json_line({"Wi": wi, "phi": 0.0, **ref}), flush=True)
        for phi in args.phi:
            sim, r = run("suspension-rheology", comm, wi, [f"suspension.phi={phi}", *args.set])
            sc = sim.scene
            phi_actual = len(sc.spheres) * sc.spheres[0].volume / float(sim.decomp.length.prod())
            z = ref["sigma_zx"]
            r.update(eta_r=r["sigma_zx"] / z, eta_r_error=r["sigma_zx_error"] / z,
                     N1_over_fluid_sigma_zx=r["N1"] / z, N1_over_fluid_error=r["N1_error"] / z,
                     N2_over_fluid_sigma_zx=r["N2"] / z, N2_over_fluid_error=r["N2_error"] / z,
                     N1_ratio=r["N1"] / ref["N1"] if wi > 0 else None, spheres=len(sc.spheres),
                     n_particles=sim.n_total())
            if comm.rank == 0:
                row = {"Wi": wi, "phi": phi_actual, "phi_asked": phi, **r, "set": args.set}
                print(json_line(row), flush=True)


if __name__ == "__main__":
    main()
