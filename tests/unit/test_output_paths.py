"""Output-path problems and failures on one rank: found on every rank before the first step, each ends the
command with one line and exit 2 (a crash: a traceback and an abort of every rank), never a hang.

Each case runs as a real `sphve` process on 1 rank and on 2 (mpiexec, with Open MPI's banner for a
non-zero exit turned off as scripts/mpi-env.sh does: OMPI_MCA_orte_execute_quiet=1). The timeout only
catches a hang; it is not a timing assertion.
"""

import os
import subprocess
import sys

import pytest

from sphve.io import kill_loop  # the child-process environment and launcher

MPIEXEC = kill_loop.MPIEXEC
RANKS = [1, pytest.param(2, marks=pytest.mark.skipif(MPIEXEC is None, reason="needs mpiexec"))]


def _run(argv, ranks, timeout=300):
    if argv[0] == "-c":  # a Python snippet instead of the sphve command
        cmd = [sys.executable, *argv] if ranks == 1 else [MPIEXEC, "-n", str(ranks), sys.executable, *argv]
    else:
        cmd = kill_loop.cmd(argv, ranks)
    return subprocess.run(cmd, env=kill_loop.env(), capture_output=True, text=True, timeout=timeout)


def _one_line_exit_2(out, *needles):
    assert out.returncode == 2, (out.returncode, out.stderr)
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert lines[0].startswith("sphve: error: ") and "Traceback" not in out.stderr
    for n in needles:
        assert n in lines[0], lines[0]
    return lines[0]


QUICK = ["run", "couette-startup", "--max-steps", "2"]


@pytest.mark.parametrize("ranks", RANKS)
def test_out_is_an_existing_file(tmp_path, ranks):
    f = tmp_path / "plain"
    f.write_text("not a folder")
    _one_line_exit_2(_run([*QUICK, "--out", str(f)], ranks), f"--out {f}: exists and is not a directory")
    assert f.read_text() == "not a folder"


@pytest.mark.parametrize("ranks", RANKS)
def test_out_cannot_be_made(tmp_path, ranks):
    """A folder under a file (and under /proc, which nobody can write, root included)."""
    f = tmp_path / "plain"
    f.write_text("x")
    _one_line_exit_2(_run([*QUICK, "--out", str(f / "sub")], ranks), "cannot create the output folder")
    _one_line_exit_2(_run([*QUICK, "--out", "/proc/sphve-never"], ranks), "--out /proc/sphve-never")


@pytest.mark.parametrize("ranks", RANKS)
def test_output_file_in_a_missing_folder(tmp_path, ranks):
    line = _one_line_exit_2(_run([*QUICK, "--out", str(tmp_path), "--set", "output.file=sub/x.h5"], ranks),
                            "does not exist")
    assert str(tmp_path / "sub") in line
    assert os.listdir(tmp_path) == []  # nothing written


@pytest.mark.parametrize("ranks", RANKS)
@pytest.mark.parametrize("name,needle", [("../up.h5", "output.file = '../up.h5'"),
                                         ("/tmp/abs.h5", "output.file = '/tmp/abs.h5'")])
def test_output_file_outside_out(tmp_path, ranks, name, needle):
    _one_line_exit_2(_run([*QUICK, "--out", str(tmp_path / "o"), "--set", f"output.file={name}"], ranks),
                     needle)
    assert not (tmp_path / "up.h5").exists() and not (tmp_path / "o").exists()


@pytest.mark.parametrize("ranks", RANKS)
def test_existing_result_is_kept_without_overwrite(tmp_path, ranks):
    """A second run into the same --out is refused, naming the file; --overwrite replaces it."""
    first = _run([*QUICK, "--out", str(tmp_path)], ranks)
    assert first.returncode == 0, first.stderr
    before = (tmp_path / "sphve.h5").stat().st_mtime_ns
    _one_line_exit_2(_run([*QUICK, "--out", str(tmp_path)], ranks), f"{tmp_path}/",
                     "exists: pass --overwrite")
    assert (tmp_path / "sphve.h5").stat().st_mtime_ns == before
    again = _run([*QUICK, "--out", str(tmp_path), "--overwrite", "--max-steps", "4"], ranks)
    assert again.returncode == 0, again.stderr
    assert "(2 frames)" in again.stdout, again.stdout  # the new run's frames only (steps 0 and 4)


@pytest.mark.parametrize("ranks", RANKS)
def test_bad_restart_file(tmp_path, ranks):
    _one_line_exit_2(_run(["run", "--restart", str(tmp_path / "none.h5"), "--out", str(tmp_path)], ranks),
                     "no such file")
    junk = tmp_path / "junk.h5"
    junk.write_bytes(os.urandom(4096))
    _one_line_exit_2(_run(["run", "--restart", str(junk), "--out", str(tmp_path)], ranks), "cannot read it")
    _one_line_exit_2(_run(["run", "couette-startup", "--restart", str(junk)], ranks), "takes no scene")


def test_restart_refuses_physics_overrides(tmp_path):
    assert _run([*QUICK, "--out", str(tmp_path)], 1).returncode == 0
    _one_line_exit_2(_run(["run", "--restart", str(tmp_path / "checkpoint.h5"), "--out", str(tmp_path),
                           "--set", "fluid.eta=2"], 1), "--set fluid.eta=2: a restart may change only")


#: One rank fails where the other goes on into a collective: without the abort the job would hang.
CRASH = """
import sys
from mpi4py import MPI
from sphve import cli
from sphve.commands import info

def broken(args, comm):
    if comm.Get_rank() == 1:
        raise RuntimeError("injected failure on rank 1")
    comm.Barrier()  # rank 0 waits here for a rank that has failed
    return 0

info.run = broken
sys.exit(cli.main(["info"]))
"""


@pytest.mark.skipif(MPIEXEC is None, reason="needs mpiexec")
def test_an_exception_on_one_rank_ends_the_job():
    """An unexpected exception on one rank prints its traceback with the rank and aborts every rank."""
    main = _run(["-c", CRASH], 2, timeout=120)
    assert main.returncode != 0
    assert "sphve: rank 1 of 2: unexpected RuntimeError: injected failure on rank 1" in main.stderr
    assert "Traceback" in main.stderr
