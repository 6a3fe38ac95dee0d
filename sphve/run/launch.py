"""Starting sphve on R ranks from a running sphve process (`sphve study --ranks`, `sphve bench`'s workers).

One place builds the command and the environment. The environment is Python's own copy of the one the
process started with (`os.environ`), never the C environment: Open MPI's singleton start (any process
that imported mpi4py) writes PMIX_* and OMPI_MCA_ess* variables into the latter, and an `mpiexec` that
inherits them joins the singleton's job instead of starting its own, exiting 1 without a word.
"""

import os
import shlex
import shutil
import subprocess
import sys

#: Open MPI's settings for running as root and on more ranks than cores (scripts/mpi-env.sh sets the same).
OPEN_MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
                "OMPI_MCA_rmaps_base_oversubscribe": "1"}

LAUNCHER_HELP = ("how to start R ranks of T threads, {ranks} and {threads} filled in (default: mpiexec -n "
                 "{ranks}, with --bind-to none for T > 1; on a cluster e.g. 'srun -n {ranks} -c {threads}')")


class LaunchError(RuntimeError):
    """A launched job failed: one line with its exit status and the command it ran."""


def check_template(template):
    """Raise ValueError naming the template when it fills in anything but {ranks} and {threads}."""
    if template is None:
        return
    try:
        template.format(ranks=1, threads=1)
    except (KeyError, IndexError, ValueError) as exc:
        raise ValueError(f"--launcher {template!r}: only {{ranks}} and {{threads}} may be filled in "
                         f"({exc!r})") from None


def launcher_argv(ranks, threads=1, template=None):
    """The launcher's words for `ranks` ranks of `threads` numba threads each."""
    if template:
        return shlex.split(template.format(ranks=ranks, threads=threads))
    mpiexec = shutil.which("mpiexec.openmpi") or shutil.which("mpiexec")
    if mpiexec is None:
        raise LaunchError("no mpiexec on PATH: install Open MPI (scripts/setup_env.sh) or give --launcher")
    return [mpiexec, "-n", str(ranks)] + (["--bind-to", "none"] if threads > 1 else [])


def child_env(threads=None):
    """The start-up environment plus Open MPI's root/oversubscription settings and NUMBA_NUM_THREADS."""
    env = dict(os.environ)
    for key, value in OPEN_MPI_ENV.items():
        env.setdefault(key, value)
    if threads is not None:
        env["NUMBA_NUM_THREADS"] = str(threads)
    return env


def python_job(ranks, args, threads=None, template=None):
    """(command, environment) that runs `python ARGS...` (this interpreter) on `ranks` ranks."""
    cmd = launcher_argv(ranks, threads or 1, template) + [sys.executable, *args]
    return cmd, child_env(threads)


def run(cmd, env, capture=False):
    """Run a launched job; its CompletedProcess, or LaunchError with the exit status and the command."""
    out = subprocess.run(cmd, env=env, capture_output=capture, text=True, check=False)
    if out.returncode != 0:
        tail = ""
        if capture and out.stderr.strip():
            tail = "; its last error line: " + out.stderr.strip().splitlines()[-1]
        raise LaunchError(f"launched job exited with status {out.returncode}: {shlex.join(cmd)}{tail}")
    return out
