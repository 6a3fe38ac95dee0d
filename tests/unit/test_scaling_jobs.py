"""The scaling tools of issue 17: the Slurm scaling job body (with mpiexec standing in for srun), the
efficiency table, and the scaling model's subdomain geometry against the ghosts a real halo holds."""

import importlib.util
import json
import os
import subprocess
from pathlib import Path

import pytest
from mpi4py import MPI

ROOT = Path(__file__).resolve().parents[2]


def _script(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / "performance" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_scaling_plot_efficiency_is_throughput_per_core_over_one_core(tmp_path):
    """Two lines of a strong-scaling job: 1 rank at 1e5 particle-steps/s, 4 ranks at 3.2e5: E = 0.8."""
    lines = tmp_path / "s.jsonl"
    rows = [{"workload": "w", "ranks": 1, "threads": 1, "n_particles": 1000, "s_per_step": 0.01,
             "particle_steps_per_s": 1e5},
            {"workload": "w", "ranks": 4, "threads": 1, "n_particles": 1000, "s_per_step": 1 / 320,
             "particle_steps_per_s": 3.2e5}]
    lines.write_text("".join(json.dumps(r) + "\n" for r in rows))
    eff = _script("scaling_plot").efficiencies(_script("scaling_plot").read([lines]))
    assert [e for *_, e in eff["w"]] == pytest.approx([1.0, 0.8])


def test_model_geometry_matches_the_halo_of_a_real_box():
    """One rank of the periodic Oldroyd-B bench box at 30^3: the model's periodic self-images
    rho [(1 + 2 w)^3 - 1] with w = 4 dx are the ghosts the halo builds (the lattice is exact: 38^3 - 30^3)."""
    from decomposition import Halo
    from sphve.core.simulation import Simulation
    from sphve.run.bench import _scene

    sim = Simulation(_scene("oldroyd-b-box", 30), MPI.COMM_SELF)
    halo = Halo(sim.decomp, sim.p["x"])
    dims, owned, remote, images, stages = _script("scaling_model").geometry(
        [1, 1, 1], (True,) * 3, 1 / 30, 4 / 30, 1)
    assert list(dims) == [1, 1, 1] and stages == 0 and remote == 0
    assert owned == pytest.approx(sim.n_owned) and images == pytest.approx(halo.n_ghost)
    assert halo.n_ghost == 38 ** 3 - 30 ** 3


def test_slurm_scaling_body_strong_and_weak(tmp_path):
    """jobs/slurm/scaling.sh on a 2-task 'allocation' with mpiexec as the launcher: strong keeps 12^3
    particles on 1 and 2 ranks, weak grows them to round(12 * 2^(1/3))^3 = 15^3; a plot is written."""
    from sphve._kernel_cache import default_dir

    env = dict(os.environ, SLURM_NTASKS="2", SLURM_JOB_ID="t", SPHVE_LAUNCHER="mpiexec.openmpi -n {ranks}",
               NUMBA_CACHE_DIR=str(default_dir()))  # the installed kernel cache, as the suite's other runs
    for k in [k for k in env if k.startswith(("OMPI_COMM_WORLD", "PMIX_"))]:
        env.pop(k)
    for kind, sizes in (("strong", [12 ** 3, 12 ** 3]), ("weak", [12 ** 3, 15 ** 3])):
        out = subprocess.run(["bash", "jobs/slurm/scaling.sh", kind, "12", "oldroyd-b-box", "1",
                              str(tmp_path)], cwd=ROOT, env=env, capture_output=True, text=True)
        assert out.returncode == 0, out.stdout + out.stderr
        rows = [json.loads(x) for x in (tmp_path / f"{kind}-t.jsonl").read_text().splitlines()]
        assert [r["ranks"] for r in rows] == [1, 2] and [r["n_particles"] for r in rows] == sizes
        assert (tmp_path / f"{kind}-t.png").stat().st_size > 1000 and "efficiency" in out.stdout
