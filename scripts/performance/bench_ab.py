"""Interleaved A/B throughput of two commits: each round runs every workload on A then on B (1 rank,
1 thread each, `python -m sphve.run.bench` (`sphve.bench` before the move) of each commit's own tree), so
a burst of load hits both alike.

    .venv/bin/python scripts/performance/bench_ab.py REF_A REF_B [--rounds 9] [--n 50] [--steps 5] \
        [--workloads oldroyd-b-box,sphere-suspension]

Prints every round's particle-steps per second and the medians, and the ratio B/A of the medians.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile


def worktree(ref, root):
    path = os.path.join(root, ref.replace("/", "_"))
    subprocess.run(["git", "worktree", "add", "--detach", "-q", path, ref], check=True)
    return path


def run(tree, workload, n, steps):
    env = dict(os.environ, PYTHONPATH=tree, NUMBA_NUM_THREADS="1")
    moved = os.path.exists(os.path.join(tree, "sphve", "run", "bench.py"))
    module = "sphve.run.bench" if moved else "sphve.bench"
    cmd = [sys.executable, "-m", module, workload, str(n), str(steps)]  # (the bench moved into run/)
    out = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True, check=True)
    return json.loads([ln for ln in out.stdout.splitlines() if ln.startswith("{")][-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--n", type=int, default=50)
    ap.add_argument("--steps", type=int, default=5)
    ap.add_argument("--workloads", default="oldroyd-b-box,sphere-suspension")
    args = ap.parse_args()
    workloads = args.workloads.split(",")
    with tempfile.TemporaryDirectory() as root:
        trees = {"A": worktree(args.a, root), "B": worktree(args.b, root)}
        try:
            for t in trees.values():  # compile every kernel once (cached in each tree)
                for w in workloads:
                    run(t, w, 12 if w != "sphere-suspension" else 25, 1)
            rates = {(w, v): [] for w in workloads for v in trees}
            for k in range(args.rounds):
                for w in workloads:
                    for v, t in trees.items():
                        r = run(t, w, args.n, args.steps)
                        rates[(w, v)].append(r["particle_steps_per_s"])
                        print(json.dumps({"round": k, "version": v, "ref": getattr(args, v.lower()),
                                          "workload": w, "particle_steps_per_s": r["particle_steps_per_s"],
                                          "s_per_step_median": r["s_per_step_median"],
                                          "bytes_per_particle": r["bytes_per_particle"]}), flush=True)
            for w in workloads:
                ma, mb = statistics.median(rates[(w, "A")]), statistics.median(rates[(w, "B")])
                print(f"{w}: A {args.a} median {ma:.4g} {[round(x) for x in rates[(w, 'A')]]}", flush=True)
                print(f"{w}: B {args.b} median {mb:.4g} {[round(x) for x in rates[(w, 'B')]]}", flush=True)
                print(f"{w}: B/A = {mb / ma:.3f}", flush=True)
        finally:
            for t in trees.values():
                subprocess.run(["git", "worktree", "remove", "--force", t], check=False)


if __name__ == "__main__":
    main()
