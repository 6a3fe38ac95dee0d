"""`sphve run`: step a scene to its end time; output and logging are actions on triggers.

The runner holds a list of actions (the H5MD snapshot writer, the progress line, the acceleration watch);
each has a trigger (`triggers.Every`) and is called when it is due, after every step. New writers and
checkpoints are new actions in that list (`default_actions`).
"""

import math
import os
import time

from . import lattice, logs
from .io.h5md import H5MDWriter, parallel_hdf5_available
from .scene import scene_to_dict
from .simulation import Simulation
from .triggers import Every


def resolved_model(scene):
    """The model keys as resolved from the preset and the scene: {dotted key: value} (also in the H5MD
    /parameters), so a run's log and its output say which discretisation produced them."""
    fl = scene.fluid
    keys = {"model": scene.model, "fluid.viscous_form": fl.viscous_form,
            "fluid.boundary_viscous_form": fl.boundary_viscous_form,
            "fluid.boundary_gradient": fl.boundary_gradient}
    for i, w in enumerate(scene.walls):
        prefix = "walls" if len(scene.walls) == 1 else f"walls.{i}"
        keys[f"{prefix}.ratio_cap"] = w.ratio_cap
        keys[f"{prefix}.d_floor"] = w.d_floor
    for i, sp in enumerate(scene.spheres):
        keys[f"spheres.{i}.ratio_cap"] = sp.ratio_cap
        keys[f"spheres.{i}.d_floor"] = sp.d_floor
        keys[f"spheres.{i}.noslip"] = sp.noslip
    return keys


def model_line(scene):
    """One line naming the resolved model: the preset, both viscous forms and the no-slip cap and floor."""
    fl = scene.fluid
    solids = [(scene.wall_key(i), w) for i, w in enumerate(scene.walls)]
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


def short_range_line(sim):
    """One line describing the short-range sphere term of a run, or None when it has none."""
    sr = next((t for t in sim.terms if hasattr(t, "sweeps")), None)
    if sr is None:
        return None
    k = sr.k
    parts = []
    if k.cut_n > 0:
        parts.append(f"lubrication cut-offs {k.cut_n:.4g} (normal), {k.cut_t:.4g} (tangential), "
                     f"eta {k.eta:.4g}" + (", with the walls" if k.lub_walls else ""))
    if k.rep_force > 0:
        parts.append(f"repulsion F_rep {k.rep_force:.4g}, tau {k.tau:.4g}, cut at {k.rep_cut / k.tau:.4g}"
                     + (", with the walls" if k.rep_walls else ""))
    return "short range: " + "; ".join(parts)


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


class Snapshots:
    """Write H5MD frames on a trigger (default: every output.every of simulated time) and at the end."""

    def __init__(self, path, sim, trigger):
        scene = sim.scene
        lo, hi = lattice.global_box(scene)
        self.path, self.trigger, self.last_step = path, trigger, None
        self.writer = H5MDWriter(path, sim.decomp, sim.n_total(), lo, hi, scene.periodic,
                                 scene_to_dict(scene), sim.polymer, n_spheres=len(scene.spheres),
                                 model=resolved_model(scene))

    def __call__(self, sim):
        self.writer.write(sim.step_count, sim.t, snapshot_fields(sim), sphere_observables(sim))
        self.last_step = sim.step_count

    def finish(self, sim):
        if self.last_step != sim.step_count:  # the final state, on schedule or not
            self(sim)

    def close(self):
        self.writer.close()


class Progress:
    """A progress line every N steps (output.log_every) and at the last step."""

    def __init__(self, nsteps, trigger):
        self.nsteps, self.trigger, self.t0, self.last_step = nsteps, trigger, time.perf_counter(), 0

    def __call__(self, sim):
        if sim.step_count == 0:
            return
        wall = time.perf_counter() - self.t0
        eta = wall / sim.step_count * (self.nsteps - sim.step_count)
        logs.get().info(f"step {sim.step_count:7d}/{self.nsteps}  t={sim.t:.5g}  dt={sim.dt:.3e}  "
                        f"wall={wall:8.1f}s  eta={eta:8.1f}s")
        self.last_step = sim.step_count

    def finish(self, sim):
        if self.last_step != sim.step_count:
            self(sim)

    def close(self):
        pass


class AccelerationWatch:
    """Warn (once) when a step's accelerations would need a smaller dt than the run's."""

    def __init__(self):
        self.trigger = Every(steps=1, at_start=False)
        self.warned = False

    def __call__(self, sim):
        if not self.warned and sim.acceleration_limit() < sim.dt:
            self.warned = True
            logs.get().warning(f"warning: step {sim.step_count}: max |a| = {sim.max_accel:.4g} sets an "
                               f"acceleration limit {sim.acceleration_limit():.4e} below dt = {sim.dt:.4e} "
                               "(reported once)")

    def finish(self, sim):
        pass

    def close(self):
        pass


def default_actions(sim, path, nsteps, log=True):
    """The actions of a plain `sphve run`: snapshots, and with ``log`` the progress line and the watch."""
    out = sim.scene.output
    actions = [Snapshots(path, sim, Every(time=out.every))]
    if log:
        actions += [Progress(nsteps, Every(steps=out.log_every, at_start=False)), AccelerationWatch()]
    return actions


def run_scene(scene, comm, out_dir=".", t_end=None, max_steps=None, log=True):
    """Run `scene` on `comm` and write `<out_dir>/<output.file>`; returns (simulation, path)."""
    log_ = logs.configure(comm)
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
        log_.info(f"sphve {scene.name}: {model_line(scene)}; {n_total} particles on {d.size} rank(s), "
                  f"dims {d.dims}, polymer={'yes' if sim.polymer else 'no'}, "
                  f"walls={'yes' if scene.walls else 'no'}, spheres={len(scene.spheres)}, "
                  f"parallel HDF5={'yes' if parallel_hdf5_available() else 'no'}")
        log_.info(sim.timestep.describe())
        if short_range_line(sim):
            log_.info(short_range_line(sim))
        note = model_warning(scene)
        if note:
            log_.warning(note)
    if sim.decomp.rank == 0:
        os.makedirs(out_dir, exist_ok=True)
    sim.decomp.barrier()
    path = os.path.join(out_dir, scene.output.file)
    actions = default_actions(sim, path, nsteps, log)
    try:
        run_actions(sim, actions, nsteps)
    finally:
        for a in actions:
            a.close()
    if log:
        log_.info(f"wrote {path} ({actions[0].writer.frames} snapshots)")
    return sim, path


def run_actions(sim, actions, nsteps):
    """Step to ``nsteps``, calling every action whose trigger is due (at the start and after each step),
    then let each finish (e.g. the final snapshot)."""

    def due():
        for a in actions:
            if a.trigger.due(sim):
                a(sim)
                a.trigger.fired(sim)

    due()
    while sim.step_count < nsteps:
        sim.step()
        due()
    for a in actions:
        a.finish(sim)
