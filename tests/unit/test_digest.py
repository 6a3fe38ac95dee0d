"""Run digests (`sphve.analysis.digest`): the benchmark quantities of a digest are the run's, and
docs/benchmarks.md's generator writes the same page from the digests once the runs are gone.

Reference: the full run's own rows (`paper_figures.pair_curve` on the run folder) and the page written from
the run folder itself; the digest keeps 7 significant digits, so the quantities agree to 1e-6 relative.
"""

import io
import shutil
import sys
from contextlib import redirect_stdout
from pathlib import Path

import numpy as np
import pytest

from sphve.analysis import digest
from sphve.analysis.paper_figures import pair_curve, run_bodies, run_name, why_not_run
from sphve.cli import main

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def pair_run(tmp_path_factory):
    """A 6-step coarse pair-small run (as tests/unit/test_benchmarks.py's) in runs/pair-small/zt0.8, with
    the launcher's pieces.log."""
    root = tmp_path_factory.mktemp("runs")
    out = root / "pair-small" / "zt0.8"
    assert main(["run", "pair-small", "--out", str(out), "--max-steps", "6", "--set", "domain.dx=0.5",
                 "--set", "output.bodies_every=2", "--set", "output.every=100"]) == 0
    (out / "pieces.log").write_text("2026-12-24T18:00:00 12.5 0\n")
    return root


def test_thin_keeps_the_ends_and_at_most_max_rows():
    assert list(digest.thin(5, 10)) == [0, 1, 2, 3, 4]
    k = digest.thin(1001, 400)
    assert k[0] == 0 and k[-1] == 1000 and len(k) <= 400 and np.all(np.diff(k) > 0)


def test_digest_gives_the_runs_quantities(pair_run, tmp_path):
    run = pair_run / "pair-small" / "zt0.8"
    scene, obs = run_bodies(run)
    path = tmp_path / "zt0.8.json"
    digest.write(str(path), digest.make(scene, obs, {"wall_s": 12.5}))
    assert digest.is_digest(str(path)) and why_not_run(str(path)) is None and run_name(str(path)) == "zt0.8"
    assert not digest.is_digest(str(run / "bodies.h5"))
    full, X, Z = pair_curve(run)
    dig, Xd, Zd = pair_curve(str(path))
    assert dig["outcome"] == full["outcome"] and dig["run"] == full["run"]
    for k in ("zt_start", "zt_end", "min_gap_over_a", "De"):
        assert dig[k] == pytest.approx(full[k], rel=1e-6, abs=1e-12)
    np.testing.assert_allclose(Zd, Z, rtol=1e-6)
    assert digest.read(str(path))[2] == {"wall_s": 12.5}


def test_benchmarks_page_from_digests_alone(pair_run, tmp_path):
    """The page (tables and figures) from runs + digests, then from the digests with the runs gone."""
    sys.path.insert(0, str(ROOT / "scripts" / "pages"))
    try:
        import benchmarks_page
    finally:
        sys.path.pop(0)
    runs, dg = tmp_path / "runs", tmp_path / "digests"
    shutil.copytree(pair_run, runs)

    def page(out):
        buf = io.StringIO()
        with redirect_stdout(buf):
            assert benchmarks_page.main(["--runs", str(runs), "--digests", str(dg), "--out", str(out)]) == 0
        return buf.getvalue()

    first = page(tmp_path / "a")
    assert (dg / "pair-small" / "zt0.8.json").exists() and "| pair | small | zt0.8 |" in first
    assert "12 s" in first or "13 s" in first  # the measured wall time of pieces.log
    shutil.rmtree(runs)
    assert page(tmp_path / "b") == first.replace(str(tmp_path / "a"), str(tmp_path / "b"))
