"""What a run will cost before it starts: particles, memory (refused beyond what the machine has) and,
for `sphve plan`, time, from the throughput and bytes per particle `sphve bench` measured on this kind
of machine (kept in ``sphve/data/throughput.json``, refreshed by `sphve bench --update-throughput`)."""

import json
import math
import os
from importlib import resources

from ..core import lattice
from ..scene.numbers import dimensionless


class ResourceError(ValueError):
    """A run that would not fit: ``str()`` is one line with the estimate and the limit."""


#: Python, numpy, numba and MPI of one rank before any particle (measured: ~150 MB of RSS).
RANK_OVERHEAD = 150e6


def measured():
    """The `sphve bench` figures this estimate uses (bytes per particle, particle-steps per second)."""
    with resources.files("sphve").joinpath("data/throughput.json").open() as f:
        return json.load(f)


#: the bench workload of a scene by its solids (spheres, else walls, else none) and whether it has a polymer
_WORKLOADS = {("spheres", True): "sphere-suspension", ("spheres", False): "newtonian-suspension",
              ("walls", True): "couette-cell", ("walls", False): "newtonian-couette",
              ("box", True): "oldroyd-b-box", ("box", False): "newtonian-box"}


def workload_of(scene):
    """The bench workload closest to a scene (spheres, else walls, else a periodic box; Oldroyd-B or
    Newtonian): its bytes per particle and throughput stand for it."""
    solids = "spheres" if scene.spheres else "walls" if scene.walls else "box"
    return _WORKLOADS[(solids, bool(scene.fluid.polymer))]


def estimate_particles(scene):
    """An upper bound of the particle count: every lattice site of the box with its wall layers (a
    sphere's boundary shells replace at most the fluid sites inside it)."""
    return lattice.n_lattice_sites(scene)


def estimate_bytes(scene, ranks):
    """Peak bytes of a run on ``ranks`` ranks: particles x measured bytes per particle (the particle
    arrays and one step's temporaries) plus a fixed overhead per rank."""
    per = measured()["bytes_per_particle"][workload_of(scene)]
    return estimate_particles(scene) * per + ranks * RANK_OVERHEAD, per


def available_bytes():
    """MemAvailable of this node (bytes), or None where /proc/meminfo is missing."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def parse_size(text):
    """'20G', '512M', '1.5T' or a number of bytes -> bytes; ValueError naming the text otherwise."""
    units = {"K": 1e3, "M": 1e6, "G": 1e9, "T": 1e12}
    t = str(text).strip().upper().removesuffix("B")
    try:
        value = float(t[:-1]) * units[t[-1]] if t and t[-1] in units else float(t)
    except (ValueError, KeyError):
        raise ValueError(f"--max-memory {text!r}: expected a size such as 20G, 512M or a number of "
                         "bytes") from None
    if not value > 0:
        raise ValueError(f"--max-memory {text!r}: must be > 0")
    return value


def _gb(b):
    """Bytes as GB, or TB from 1000 GB."""
    return f"{b / 1e12:.3g} TB" if b >= 1e12 else f"{b / 1e9:.3g} GB"


def check_memory(scene, ranks, node_ranks, max_memory=None):
    """Refuse (ResourceError) a run whose estimated memory exceeds ``max_memory`` (bytes, all ranks) or the
    available memory of this node for its ``node_ranks`` ranks; returns the estimate (bytes, all ranks)."""
    total, per = estimate_bytes(scene, ranks)
    n = estimate_particles(scene)
    what = f"~{_gb(total)} for {n:.4g} particles ({per:.0f} B per particle measured by sphve bench, + " \
           f"{RANK_OVERHEAD / 1e6:.0f} MB per rank)"
    if max_memory is not None and total > max_memory:
        raise ResourceError(f"the scene needs {what}, more than --max-memory {_gb(max_memory)}: use a "
                            "coarser domain.dx or a smaller domain.size")
    avail = available_bytes()
    if avail is not None:
        here = total * node_ranks / ranks
        if here > avail:
            raise ResourceError(f"the scene needs {what}; the {node_ranks} rank(s) on this node would need "
                                f"~{_gb(here)}, more than its {_gb(avail)} available: use more nodes, a "
                                "coarser domain.dx or a smaller domain.size")
    return total


def seconds_for(kinds, steps, ranks, threads, polymer):
    """The time model: per step a fixed cost (measured on 1 and 2 ranks; more ranks take the 2-rank one)
    plus the particles of ``kinds`` ({"fluid": n, "wall": n, "sphere": n}) at their measured single-core
    cost per particle-step in this fluid model (fluid and wall particles at a walled box's cost where there
    are walls, a periodic box's otherwise; each sphere particle at what it adds, its fluid-boundary pairs),
    over the cores times the measured 2-rank parallel efficiency (an estimate: docs/accuracy.md checks it
    against the studies)."""
    m = measured()
    cost = m["s_per_particle_step"]["oldroyd-b" if polymer else "newtonian"]
    cores = ranks * threads
    eff = 1.0 if cores == 1 else m["parallel_efficiency"]
    fixed = m["step_overhead_s"][str(min(ranks, 2))]
    box = cost["walled" if kinds.get("wall") else "periodic"]
    work = (kinds.get("fluid", 0) + kinds.get("wall", 0)) * box + kinds.get("sphere", 0) * cost["sphere"]
    return steps * (fixed + work / (cores * eff))


def predicted_seconds(scene, steps, ranks, threads=1):
    """Wall seconds of ``steps`` steps of ``scene`` on ``ranks`` x ``threads`` cores (`seconds_for`)."""
    return seconds_for(particle_kinds(scene), steps, ranks, threads, scene.fluid.polymer)


def env_cores():
    """Cores this process may use (affinity), for the plan's default."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def particle_kinds(scene):
    """The particle count of each kind without building the scene: the lattice's fluid sites less the
    fluid sites inside each sphere (its volume over dx^3), its wall layers, each sphere's boundary shells."""
    from ..bodies.spheres import sphere_offsets

    dx = scene.domain.dx
    n_box = int(math.prod(int(v) for v in lattice.lattice_counts(scene)))
    fluid, spheres, shells = float(n_box), 0, {}
    for sp in scene.spheres:
        key = (sp.radius, sp.all_shells, sp.shells)
        if key not in shells:
            shells[key] = len(sphere_offsets(scene, sp))
        spheres += shells[key]
        fluid -= 4.0 / 3.0 * math.pi * sp.radius ** 3 / dx ** 3
    return {"fluid": int(round(fluid)), "wall": lattice.n_lattice_sites(scene) - n_box, "sphere": spheres}


def count_particles(scene):
    """The particle count of a scene without building it (`particle_kinds` summed)."""
    return sum(particle_kinds(scene).values())


def _factor_of(scene, limit):
    """The `time.*_factor` on ``limit`` (None for the limits without one: relaxation, a fixed dt)."""
    from ..scene.schema import DT_FACTOR_KEYS

    key = f"{limit}_factor"
    return getattr(scene.time, key) if key in DT_FACTOR_KEYS else None


def plan(scene, ranks=1, threads=1):
    """What a run of ``scene`` costs: particles, dt and its binding limit, steps, memory, predicted wall
    time and core-hours (a dict; `sphve plan` prints it). dt, its limit and the steps are the run's own
    (`timestep.scene_timestep`, as `Simulation` takes them), up to the initial accelerations a run may
    tighten dt for."""
    from ..core.timestep import scene_timestep

    ts = scene_timestep(scene)  # what `Simulation` takes: the plan cannot drift from the run
    steps = ts.steps
    total, per = estimate_bytes(scene, ranks)
    wall = predicted_seconds(scene, steps, ranks, threads)
    m = measured()
    kinds = particle_kinds(scene)
    return {"scene": scene.name, "n_particles": sum(kinds.values()), "n_of_kinds": kinds, "dt": ts.dt,
            "dt_limit": ts.binding, "limits": ts.limits, "dt_factor": _factor_of(scene, ts.binding),
            "steps": steps, "t_end": scene.time.t_end,
            "memory_bytes": total, "bytes_per_particle": per, "ranks": ranks, "threads": threads,
            "predicted_wall_s": wall, "predicted_core_hours": wall * ranks * threads / 3600.0,
            "workload": workload_of(scene), "throughput_source": m.get("source", ""),
            "numbers": dimensionless(scene)}
