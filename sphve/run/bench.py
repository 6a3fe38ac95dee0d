"""`sphve bench`: step-time, throughput and phase breakdown of standard workloads on given layouts.

Run plainly, it launches one `mpiexec -n R` worker per layout (ranks x numba threads) and prints
their results; each worker measures the step loop only, after a warm-up step that compiles (or loads
from cache) every kernel. Compare figures only within one run: the machines are shared and noisy.
"""

import json
import os
import resource
import statistics
import subprocess
import sys
import time

WORKLOADS = {
    # name -> scene overrides on top of the periodic Oldroyd-B box (size set from --n)
    "oldroyd-b-box": [],
    "newtonian-box": ["fluid.beta=0.0"],
    "couette-cell": ["walls.normal='z'", "walls.velocity_low=[-1.0, 0.0, 0.0]",
                     "walls.velocity_high=[1.0, 0.0, 0.0]"],
    # 125 free spheres on a 5^3 grid in the Oldroyd-B box (radius 0.3 of the grid spacing, >= 2 dx),
    # settling under a small force (the paper's sedimentation set-up); lubrication and repulsion are on (the
    # scene defaults) but find no pair in reach while the gaps 0.2 - 2 r stay above 2.5 dx (n >= 40)
    "sphere-suspension": [],
    # the same two with a Newtonian fluid (no conformation work): `sphve plan` times Newtonian scenes by them
    "newtonian-couette": ["fluid.beta=0.0", "walls.normal='z'", "walls.velocity_low=[-1.0, 0.0, 0.0]",
                          "walls.velocity_high=[1.0, 0.0, 0.0]"],
    "newtonian-suspension": ["fluid.beta=0.0"],
}
SUSPENSION_GRID = 5


def check_size(workload, n):
    """Raise ValueError if the workload cannot be built at n particles per side."""
    if n < 8:
        raise ValueError(f"--n {n}: the box needs at least 8 particles per side (two cut-offs)")
    spacing = 1.0 / SUSPENSION_GRID
    if workload.endswith("suspension") and not 2 * max(0.3 * spacing, 2.0 / n) < spacing:
        raise ValueError(f"--n {n}: sphere-suspension needs n > {4 * SUSPENSION_GRID} (spheres of radius "
                         f">= 2 dx on a {SUSPENSION_GRID}^3 grid would touch)")


def suspension_spheres(n, grid=SUSPENSION_GRID):
    """The sphere tables of the sphere-suspension workload in the unit box at lattice spacing 1/n."""
    spacing = 1.0 / grid
    radius = max(0.3 * spacing, 2.0 / n)
    return [{"centre": [(i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing], "radius": radius,
             "force": [0.0, 0.0, -1e-3]}
            for i in range(grid) for j in range(grid) for k in range(grid)]


def _scene(workload, n):
    from ..scene import apply_overrides, load_scene, scene_data

    dx = 1.0 / n
    over = [f"domain.dx={dx!r}", "domain.size=[1.0, 1.0, 1.0]"] + WORKLOADS[workload]
    data = scene_data("periodic-box-oldroyd-b")
    apply_overrides(data, over)
    if workload.endswith("suspension"):
        data["spheres"] = suspension_spheres(n)
    return load_scene(data)


def _count_pairs(sim):
    """Unordered pairs within r_cut (at least one owned) evaluated by one pass (collective sum)."""
    from ..core.neighbours import count_pairs

    halo, _, place = sim.ghosts([], [])
    cols = sim.columns(halo, place)
    pairs = count_pairs(cols.table, cols.pos, sim.r_cut)
    return sim.decomp.sum_int(pairs)


def _step_array_bytes(sim):
    """Peak bytes of the particle arrays and everything one step allocates (ghosts, cells, ...).

    numpy reports its allocations to tracemalloc. The state arrays are first replaced by traced
    copies, so the peak of one step counts them while they live (the migration copies them, the old
    ones are freed) together with the halo copies, the cell list and columns, the sorted copies and
    the per-thread accumulators (the step's reused work arrays are dropped first, so they count too).
    """
    import tracemalloc

    tracemalloc.start()
    sim.set_rows({k: (None if a is None else a.copy()) for k, a in sim.p.items()}, with_rates=True)
    sim.scratch.clear()  # the reused work arrays are allocated again, traced, in this step
    tracemalloc.reset_peak()
    sim.step()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak


def first_step_seconds(workload, n, cache_dir):
    """Wall seconds of a fresh process from start to the end of its first step (imports included)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir, NUMBA_NUM_THREADS="1")
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "sphve.run.bench", "--first-step", workload, str(n)], env=env,
                   check=True, capture_output=True)
    return time.perf_counter() - t0


def worker(workload, n, steps):
    """Measure one workload on COMM_WORLD; returns the result dict (rank 0) or None."""
    import numba
    from mpi4py import MPI

    from ..core.simulation import Simulation
    from .actions import EachStep
    from .control import RunControl
    from .loop import advance

    sim = Simulation(_scene(workload, n), MPI.COMM_WORLD)
    dec = sim.decomp
    t0 = time.perf_counter()
    sim.step()
    compile_s = dec.max(time.perf_counter() - t0)
    sim.timers.reset()
    dec.barrier()
    t0 = time.perf_counter()
    marks = [t0]
    # the run loop of every command, with no actions but the clock after each step
    clock = EachStep(lambda _: marks.append(time.perf_counter()))
    advance(sim, RunControl(max_steps=sim.step_count + steps), [clock])
    dec.barrier()
    wall = time.perf_counter() - t0
    # the slowest rank's time of every step; its median shrugs off a burst of load on the machine
    step_s = [dec.max(b - a) for a, b in zip(marks[:-1], marks[1:], strict=True)]
    phases = {k: dec.max(v) for k, v in sorted(sim.timers.total.items())}  # same phase set on all ranks
    n_total = sim.n_total()
    kinds = sim.n_of_kinds()
    pairs = _count_pairs(sim)
    rss = dec.sum_int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
    array_bytes = dec.sum_int(_step_array_bytes(sim))
    if dec.rank != 0:
        return None
    ranks, threads = dec.size, numba.get_num_threads()
    return {
        "workload": workload, "n_particles": int(n_total), "n_of_kinds": kinds, "ranks": ranks,
        "threads": threads,
        "steps": steps, "s_per_step": wall / steps, "s_per_step_median": statistics.median(step_s),
        "particle_steps_per_s": n_total * steps / wall,
        "particle_steps_per_s_per_core": n_total * steps / wall / (ranks * threads),
        "pair_evals_per_s": 2 * pairs * steps / wall,  # density pass + force pass
        "phase_share": {k: v / wall for k, v in phases.items()},
        "bytes_per_particle": array_bytes / n_total,  # particle arrays + one step's peak temporaries
        "rss_bytes_per_particle": rss / n_total,  # peak RSS of all ranks (includes the Python runtime)
        "compile_s": compile_s,
    }


#: Layouts (ranks, threads) measured when none are given: all three for the Oldroyd-B box, 1x1 otherwise.
DEFAULT_LAYOUTS = {"oldroyd-b-box": [(1, 1), (2, 1), (1, 2)]}


def _run_worker(workload, ranks, threads, n, steps, launcher=None):
    """One measurement in its own `mpiexec -n ranks` (or ``launcher``, a command template with {ranks}
    and {threads}, e.g. srun on a cluster) with ``threads`` numba threads per rank."""
    from .launch import python_job, run

    cmd, env = python_job(ranks, ["-m", "sphve.run.bench", workload, str(n), str(steps)], threads, launcher)
    out = run(cmd, env, capture=True)
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith("{")]
    if not lines:
        from .launch import LaunchError

        raise LaunchError(f"bench worker printed no result: {' '.join(cmd)}")
    return json.loads(lines[-1])


def launch(layouts, workloads, n, steps, as_json, repeat=1, launcher=None):
    """Run each (workload, ranks, threads) in its own mpiexec and print the results.

    ``layouts`` None means each workload's default (DEFAULT_LAYOUTS, else 1 rank x 1 thread). With
    ``repeat`` > 1 the layouts of a workload are run in turn ``repeat`` times (so a burst of load on
    the machine hits all of them alike) and each reports its median run, with every run's figure in
    ``runs_particle_steps_per_s``.
    """
    results = []
    for workload in workloads:
        lays = layouts or DEFAULT_LAYOUTS.get(workload, [(1, 1)])
        runs = {lay: [] for lay in lays}
        for _ in range(repeat):
            for ranks, threads in lays:
                runs[(ranks, threads)].append(_run_worker(workload, ranks, threads, n, steps, launcher))
        for lay in lays:
            rs = sorted(runs[lay], key=lambda r: r["s_per_step"])
            res = dict(rs[(len(rs) - 1) // 2])  # the median run (lower median for an even count)
            if repeat > 1:
                res["runs_particle_steps_per_s"] = [r["particle_steps_per_s"] for r in runs[lay]]
            results.append(res)
            if as_json:
                print(json.dumps(res), flush=True)
            else:
                share = ", ".join(f"{k} {v:.0%}" for k, v in res["phase_share"].items())
                print(f"{workload:15s} N={res['n_particles']:7d} {res['ranks']}x{res['threads']}: "
                      f"{res['s_per_step']:.3f} s/step, {res['particle_steps_per_s']:.3e} particle-steps/s, "
                      f"{res['pair_evals_per_s']:.2e} pairs/s, {res['bytes_per_particle']:.0f} B/particle "
                      f"(RSS {res['rss_bytes_per_particle']:.0f}), "
                      f"compile {res['compile_s']:.1f} s | {share}", flush=True)
    base = {(r["workload"]): r for r in results if r["ranks"] == 1 and r["threads"] == 1}
    for r in results:
        b = base.get(r["workload"])
        if b and (r["ranks"], r["threads"]) != (1, 1):
            p = r["ranks"] * r["threads"]
            eff = b["s_per_step"] / (p * r["s_per_step"])
            eff_med = b["s_per_step_median"] / (p * r["s_per_step_median"])
            msg = {"workload": r["workload"], "ranks": r["ranks"], "threads": r["threads"],
                   "parallel_efficiency": eff, "parallel_efficiency_median_step": eff_med}
            print(json.dumps(msg) if as_json else
                  f"{r['workload']}: parallel efficiency {r['ranks']}x{r['threads']} vs 1x1 = {eff:.3f} "
                  f"(whole loop), {eff_med:.3f} (median step)", flush=True)
    return results


def start_up(as_json, workload="oldroyd-b-box", n=10):
    """Cold (empty kernel cache) and warm (cached) start of a small run: process start to first step."""
    import tempfile

    with tempfile.TemporaryDirectory() as cache:
        cold = first_step_seconds(workload, n, cache)
        warm = first_step_seconds(workload, n, cache)
    res = {"workload": workload, "n_particles": n**3, "cold_start_s": cold, "warm_start_s": warm}
    print(json.dumps(res) if as_json else
          f"start-up of a {n**3}-particle {workload} run, process start to end of first step: "
          f"cold (empty numba cache) {cold:.1f} s, warm (cached) {warm:.1f} s", flush=True)
    return res


def _worker_main(argv):
    """The body of a worker process (`python -m sphve.run.bench ...`, launched by `launch` and `start_up`)."""
    from mpi4py import MPI

    if argv[1] == "--first-step":
        from ..core.simulation import Simulation

        Simulation(_scene(argv[2], int(argv[3])), MPI.COMM_WORLD).step()
    else:
        res = worker(argv[1], int(argv[2]), int(argv[3]))
        if res is not None:
            print(json.dumps(res), flush=True)


if __name__ == "__main__":
    try:
        _worker_main(sys.argv)
    except SystemExit:
        raise
    except BaseException as exc:  # one failed rank ends the whole worker job (no rank left waiting)
        from mpi4py import MPI

        from ..commands._common import abort_job

        abort_job(MPI.COMM_WORLD, exc)
