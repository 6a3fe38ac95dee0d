"""`sphve run`: step a scene to its end time, log progress on rank 0 and write the H5MD trajectory."""

import math
import os
import time

from . import lattice
from .io.h5md import H5MDWriter, parallel_hdf5_available
from .scene import scene_to_dict
from .simulation import Simulation


def resolved_model(scene):
    """The model keys as resolved from the preset and the scene: {dotted key: value} (also in the H5MD
    /parameters), so a run's log and its output say which discretisation produced them."""
    fl = scene.fluid
    keys = {"model": scene.model, "fluid.viscous_form": fl.viscous_form,
            "fluid.boundary_viscous_form": fl.boundary_viscous_form,
            "fluid.boundary_gradient": fl.boundary_gradient}
    if scene.walls is not None:
        keys["walls.ratio_cap"] = scene.walls.ratio_cap
        keys["walls.d_floor"] = scene.walls.d_floor
    for i, sp in enumerate(scene.spheres):
        keys[f"spheres.{i}.ratio_cap"] = sp.ratio_cap
        keys[f"spheres.{i}.d_floor"] = sp.d_floor
        keys[f"spheres.{i}.noslip"] = sp.noslip
    return keys


def model_line(scene):
    """One line naming the resolved model: the preset, both viscous forms and the no-slip cap and floor."""
    fl = scene.fluid
    solids = [("walls", scene.walls)] if scene.walls is not None else []
    solids += [(f"spheres[{i}]", sp) for i, sp in enumerate(scene.spheres)]
    parts = [f"model {scene.model!r}: viscous {fl.viscous_form} (fluid pairs), {fl.boundary_viscous_form} "
             "(boundary pairs)"]
    seen = {}
    for name, solid in solids:
        seen.setdefault((solid.ratio_cap, solid.d_floor), []).append(name)
    for (cap, floor), names in seen.items():
        what = ",".join(names) if len(names) <= 3 else f"{names[0]}..{names[-1]}"
        parts.append(f"{what} cap {cap:g} floor {floor:g} dx")
    return "; ".join(parts)


def model_warning(scene):
    """A warning line when the scene combines Morris's viscous form with spheres free to rotate, else None.

    Morris's pair force is not central, so it puts a spurious torque on a rotating sphere (free rotation
    38% too fast at a = 5 dx, docs/validation.md).
    """
    free = [i for i, s in enumerate(scene.spheres) if s.motion == "free"]
    if scene.fluid.viscous_form != "morris" or not free:
        return None
    return (f"warning: fluid.viscous_form = 'morris' with free spheres {free}: its non-central pair forces "
            "turn free spheres too fast (38% at a = 5 dx); the paper's 'hu-adams' form conserves angular "
            "momentum (docs/validation.md)")


def rank0_print(comm, *args):
    """Print on rank 0 only (the only output sphve makes outside the decomposition layer)."""
    if comm.Get_rank() == 0:
        print(*args, flush=True)


def snapshot_fields(sim):
    """The per-particle arrays the writer stores, for this rank's owned particles."""
    p = sim.p
    fields = {"x": p["x"], "v": p["v"], "gid": p["gid"], "kind": p["kind"], "body": p["body"],
              "rho": sim.mass * p["d"]}
    if sim.polymer:
        fields["c"] = p["c"]
    return fields


def sphere_observables(sim):
    """The rigid-body state of every sphere for the writer, or None without spheres."""
    s = sim.spheres
    if s is None:
        return None
    return {"position": s.centre, "velocity": s.velocity, "angular_velocity": s.omega, "orientation": s.quat,
            "force": s.force, "torque": s.torque}


def run_scene(scene, comm, out_dir=".", t_end=None, max_steps=None, log=True):
    """Run `scene` on `comm` and write `<out_dir>/<output.file>`; returns (simulation, path)."""
    sim = Simulation(scene, comm)
    sim.initialise()
    t_end = scene.time.t_end if t_end is None else t_end
    max_steps = max_steps if max_steps is not None else (scene.time.max_steps or None)
    nsteps = math.ceil(t_end / sim.dt - 1e-9)
    if max_steps is not None:
        nsteps = min(nsteps, max_steps)
    n_total = sim.n_total()
    if log:
        d = sim.decomp
        rank0_print(comm, f"sphve {scene.name}: {model_line(scene)}; {n_total} particles on {d.size} "
                    "rank(s), "
                    f"dims {d.dims}, polymer={'yes' if sim.polymer else 'no'}, "
                    f"walls={'yes' if scene.walls else 'no'}, spheres={len(scene.spheres)}, "
                    f"parallel HDF5={'yes' if parallel_hdf5_available() else 'no'}")
        rank0_print(comm, sim.timestep.describe())
        note = model_warning(scene)
        if note:
            rank0_print(comm, note)
    if sim.decomp.rank == 0:
        os.makedirs(out_dir, exist_ok=True)
    sim.decomp.barrier()
    path = os.path.join(out_dir, scene.output.file)
    lo, hi = lattice.global_box(scene)
    writer = H5MDWriter(path, sim.decomp, n_total, lo, hi, scene.periodic, scene_to_dict(scene), sim.polymer,
                        n_spheres=len(scene.spheres), model=resolved_model(scene))
    every = scene.output.every
    next_out = 0.0
    t0 = time.perf_counter()
    warned = False
    try:
        for k in range(nsteps + 1):
            if sim.t >= next_out - 1e-9 * sim.dt or k == nsteps:
                writer.write(sim.step_count, sim.t, snapshot_fields(sim), sphere_observables(sim))
                while next_out <= sim.t + 1e-9 * sim.dt:
                    next_out += every
            if k == nsteps:
                break
            sim.step()
            if not warned and sim.acceleration_limit() < sim.dt:
                warned = True
                rank0_print(comm, f"warning: step {sim.step_count}: max |a| = {sim.max_accel:.4g} sets an "
                            f"acceleration limit {sim.acceleration_limit():.4e} below dt = {sim.dt:.4e} "
                            "(reported once)")
            if log and (sim.step_count % scene.output.log_every == 0 or sim.step_count == nsteps):
                wall = time.perf_counter() - t0
                eta = wall / sim.step_count * (nsteps - sim.step_count)
                rank0_print(comm, f"step {sim.step_count:7d}/{nsteps}  t={sim.t:.5g}  dt={sim.dt:.3e}  "
                            f"wall={wall:8.1f}s  eta={eta:8.1f}s")
    finally:
        writer.close()
    if log:
        rank0_print(comm, f"wrote {path} ({writer.frames} snapshots)")
    return sim, path
