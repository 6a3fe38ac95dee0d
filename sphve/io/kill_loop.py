"""Kill loop: SIGKILL a running `sphve run` at random moments and check what it leaves (docs/output.md).

    . scripts/mpi-env.sh && .venv/bin/python -m sphve.io.kill_loop --trials 10 --ranks 2

Each trial starts the small Oldroyd-B channel (couette-startup, 1920 particles) writing a frame every
2 steps and a checkpoint every 4 steps of simulated time, waits for its third frame, sleeps a random
0-1.5 s (so the kill lands anywhere: inside a step, a frame write, a checkpoint write, an index
rename), then SIGKILLs the launcher and every rank at once. It then checks that the index opens, that
its frames are consecutive (0, 2, 4, ...) and each one reads completely, that the checkpoint opens, and
that a restart from it continues the same files. Prints one line per trial and a summary; exits 1 on
any failure. tests/unit/test_output_files.py runs two trials per rank count through `kill_trial`.
"""

import argparse
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

MPIEXEC = shutil.which("mpiexec.openmpi") or shutil.which("mpiexec")
#: A small Oldroyd-B channel (1920 particles): a few ms a step once compiled.
SMALL = ["couette-startup", "--set", "time.t_end=1000"]
DT = 1.5151515151515152e-03  # couette-startup's automatic dt
EVERY = 2  # steps between frames


class KillCheckError(RuntimeError):
    """What a kill left is not what it must be."""


def _require(ok, message):
    if not ok:
        raise KillCheckError(message)


def env():
    """The environment of a child run: 1 numba thread, Open MPI as root, no banner on a non-zero exit."""
    env = {k: v for k, v in os.environ.items() if k != "SPHVE_SMOKE"}  # a trial must outlive its kill
    return dict(env, NUMBA_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1",
                OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1",
                OMPI_MCA_btl_vader_single_copy_mechanism="none", OMPI_MCA_orte_execute_quiet="1")


def cmd(args, ranks=1):
    """The command line of `sphve ARGS` on ``ranks`` ranks."""
    base = [sys.executable, "-m", "sphve.cli", *args]
    return base if ranks == 1 else [MPIEXEC, "-n", str(ranks), *base]


def start(args, ranks=1):
    """A `sphve` process in its own session; stdout and stderr are piped."""
    return subprocess.Popen(cmd(args, ranks), env=env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)


def descendants(pid):
    """The process ids below ``pid`` (mpiexec starts its ranks in their own process groups)."""
    children = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(entry))
    out, todo = [], [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out.append(c)
            todo.append(c)
    return out


def kill_all(proc):
    """SIGKILL the launcher and every rank at the same moment (what a batch limit or the OOM killer does)."""
    for pid in [proc.pid] + descendants(proc.pid):
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    proc.wait(timeout=60)


def frames(path):
    """The steps of the particle frames an index lists."""
    with h5py.File(path, "r") as f:
        return [int(s) for s in f["particles/all/id/step"][()]]


def wait_for_frames(path, n, proc, limit=300):
    """Wait until the index at ``path`` lists ``n`` frames (the run must still be going)."""
    t0 = time.time()
    while time.time() - t0 < limit:
        if proc.poll() is not None:
            raise KillCheckError(f"the run ended early: {proc.communicate()}")
        try:
            if os.path.exists(path) and len(frames(path)) >= n:
                return
        except OSError:
            pass  # between two renames of the index
        time.sleep(0.05)
    raise KillCheckError(f"no {n} frames in {limit} s")


def check_after_kill(out):
    """The index opens; its frames are consecutive and read completely; no completed frame file but the
    one in flight is missing from it; the checkpoint opens. Returns (frame steps, checkpoint step)."""
    from sphve.io.checkpoint import read_header
    from sphve.io.h5md import read_frame

    index = os.path.join(out, "sphve.h5")
    steps = frames(index)
    _require(steps == list(range(0, EVERY * len(steps), EVERY)), f"frames not consecutive: {steps}")
    for k in range(len(steps)):
        fr = read_frame(index, k, ("position", "velocity", "id", "conformation"))
        _require(fr["step"] == steps[k], f"frame {k}: step {fr['step']} != {steps[k]}")
        _require(bool(np.isfinite(fr["position"]).all()), f"frame {k}: non-finite positions")
        _require(len(np.unique(fr["id"])) == len(fr["id"]), f"frame {k}: repeated ids")
    # a frame counts once the index lists it: at most the one in flight (its file renamed, the index not
    # yet) may be in the folder unlisted
    done = [f for f in os.listdir(os.path.join(out, "sphve.frames")) if f.startswith("frame-") and
            f.endswith(".h5")]
    _require(len(done) - len(steps) in (0, 1), f"{len(done)} frame files but {len(steps)} frames listed")
    head = read_header(os.path.join(out, "checkpoint.h5"))
    _require(int(head["step"]) > 0, "the checkpoint is at step 0")
    return steps, int(head["step"])


def kill_trial(out, ranks, rng, sleep_max=1.5, more=4):
    """One kill and its checks, then a restart that continues the files ``more`` steps past the checkpoint.
    Returns {"frames", "checkpoint_step", "slept_s", "frames_after_restart"}."""
    proc = start(["run", *SMALL, "--out", str(out), "--set", f"output.every_steps={EVERY}",
                  "--set", "output.every=1000", f"--set=output.checkpoint_every={4 * DT}"], ranks)
    wait_for_frames(os.path.join(out, "sphve.h5"), 3, proc)
    slept = rng.uniform(0.0, sleep_max)
    time.sleep(slept)
    kill_all(proc)
    steps, ck = check_after_kill(out)
    done = subprocess.run(cmd(["run", "--restart", os.path.join(out, "checkpoint.h5"), "--out", str(out),
                               "--max-steps", str(ck + more)], ranks), env=env(), capture_output=True,
                          text=True, timeout=300)
    _require(done.returncode == 0, f"the restart failed: {done.stderr}")
    after = frames(os.path.join(out, "sphve.h5"))
    _require(after[-1] == ck + more and after == sorted(set(after)), f"frames after the restart: {after}")
    kept = [s for s in steps if s <= ck]
    _require(after[:len(kept)] == kept, f"the restart lost frames before its checkpoint: {after}")
    return {"frames": len(steps), "checkpoint_step": ck, "slept_s": slept, "frames_after_restart": len(after)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--seed", type=int, default=2026)
    args = ap.parse_args()
    if os.environ.get("SPHVE_SMOKE") and args.trials > 1:  # the shortened form (run/smoke.py): one trial
        print(f"smoke run (SPHVE_SMOKE): 1 trial of the {args.trials} asked")
        args.trials = 1
    rng = random.Random(args.seed)
    base = tempfile.mkdtemp(prefix="sphve-kill-")
    failures = 0
    for k in range(args.trials):
        try:
            r = kill_trial(os.path.join(base, f"trial{k}"), args.ranks, rng)
            print(f"trial {k}: killed after {r['slept_s']:.2f} s: {r['frames']} frames readable, checkpoint "
                  f"at step {r['checkpoint_step']}, restart ok ({r['frames_after_restart']} frames)")
        except KillCheckError as exc:
            failures += 1
            print(f"trial {k}: FAILED: {exc}")
    print(f"{args.trials - failures}/{args.trials} kills left every complete frame readable and a checkpoint "
          f"that restarts ({args.ranks} rank(s))")
    shutil.rmtree(base)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
