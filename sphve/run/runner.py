"""`sphve run`: step a scene to its end time; output, checkpoints and logging are actions on triggers.

The runner holds a list of actions (`run.actions.Action`: the time-step control and the guards, the
particle writers, the per-body writer, the progress line, the load balance, the checkpoints); each has a
trigger (`triggers.Every`, or the checkpoints' own) and is called when it is due, after every step, then
finishes (last frame, last checkpoint) at the end or when a signal stops the run. The end and the stop
requests are a `run.control.RunControl`'s; the loop is `run.loop.advance` (`default_actions`, `run_scene`).
"""

import os
import time
from typing import NamedTuple

import numpy as np

from decomposition import ranks_on_node

from ..core import lattice, state
from ..core.simulation import Simulation
from ..core.timestep import TimeStepError, overshoot
from ..io.checkpoint import CheckpointError, write_checkpoint
from ..io.h5md import H5MDFile, OutputMeta, parallel_hdf5_available
from ..io.paths import prepare_output, result_files
from ..physics import diagnostics
from ..scene import scene_to_dict
from ..scene.schema import CHECKPOINT_FILE, GUARD_CHECKPOINT
from . import logs
from .actions import Action
from .control import RunControl
from .guards import GuardViolation
from .loop import advance, guard_actions
from .resources import check_memory
from .signals import CAUGHT, StopSignals, name_of
from .triggers import Every


def resolved_model(scene):
    """The model keys as resolved from the preset and the scene: {dotted key: value} (also in the H5MD
    /parameters), so a run's log and its output say which discretisation produced them."""
    fl = scene.fluid
    keys = {"model": scene.model, "fluid.viscous_form": fl.viscous_form,
            "fluid.boundary_viscous_form": fl.boundary_viscous_form,
            "fluid.boundary_gradient": fl.boundary_gradient, "fluid.boundary_pressure": fl.boundary_pressure}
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
        normal = (f"calibrated sigma(s) tapered to 0 by {k.taper1:.4g} (normal)" if k.calibrated
                  else f"cut-offs {k.cut_n:.4g} (normal)")
        tangential = ("calibrated sigma_t(s)" if k.calibrated and k.tan_s.shape[0] else f"{k.cut_t:.4g}")
        parts.append(f"lubrication {normal}, {tangential} (tangential), "
                     f"eta {k.eta:.4g}" + (", with the walls" if k.lub_walls else ""))
    if k.rep_force > 0:
        parts.append(f"repulsion F_rep {k.rep_force:.4g}, tau {k.tau:.4g}, cut at {k.rep_cut / k.tau:.4g}"
                     + (", with the walls" if k.rep_walls else ""))
    return "short range: " + "; ".join(parts)


def scene_warnings(scene):
    """Lines for scene keys that have no effect in this combination (a warning, not an error)."""
    notes = []
    fl = scene.fluid
    if not fl.polymer and fl.relaxation_time > 0:
        notes.append(f"warning: fluid.relaxation_time = {fl.relaxation_time:g} has no effect: fluid.beta = 0 "
                     "(a Newtonian solvent, no conformation tensor)")
    note = model_warning(scene)
    if note:
        notes.append(note)
    return notes


def model_warning(scene):
    """A warning line when the scene combines Morris's viscous form with spheres free to rotate, else None.

    Morris's pair force is not central, so it puts a spurious torque on a rotating sphere (free rotation
    35% too fast at a = 5 dx: the model = "morris" row of sphere-rotation-newtonian, docs/validation.md).
    """
    free = [i for i, s in enumerate(scene.spheres) if s.motion == "free"]
    if scene.fluid.viscous_form != "morris" or not free:
        return None
    return (f"warning: fluid.viscous_form = 'morris' with free spheres {free}: its non-central pair forces "
            "turn free spheres too fast (35% at a = 5 dx); the paper's 'hu-adams' form conserves angular "
            "momentum (docs/validation.md)")


def particle_fields(sim):
    """The per-particle arrays the writers can store, for this rank's owned particles (state keys)."""
    p = sim.p
    fields = {"x": p["x"], "v": p["v"], "gid": p["gid"], "kind": p["kind"], "body": p["body"],
              "rho": sim.mass * p["d"]}
    if sim.polymer:
        c = p["c"]
        fields["c"] = c
        fields["trc"] = c[:, 0] + c[:, 3] + c[:, 5]
    return fields


def output_meta(sim):
    """What every output file of ``sim`` states besides its frames."""
    scene = sim.scene
    lo, hi = lattice.global_box(scene)
    return OutputMeta(lo, hi, scene.periodic, scene_to_dict(scene), resolved_model(scene), sim.n_total(),
                      n_spheres=len(scene.spheres), n_wall_bodies=2 * len(scene.walls), polymer=sim.polymer,
                      stress=scene.shear is not None)


def body_observables(sim, meta):
    """One row of the per-body writer: sphere state, wall forces, global diagnostics (collective: two
    fused reductions over the ranks) and, under Lees-Edwards shear, the stress tensor by parts (one more pair
    pass and reduction)."""
    p, coef = sim.p, sim.coef
    fluid = p["kind"] == state.FLUID
    ke = diagnostics.kinetic_energy(p["v"], coef.mass, fluid)
    err = diagnostics.max_density_error(p["d"], coef.mass, sim.scene.fluid.rho, fluid)
    neg_eig = -diagnostics.min_conformation_eigenvalue(p["c"], fluid) if sim.polymer else -np.inf
    sums = sim.decomp.sum(np.concatenate(([ke], sim.wall_force_local.ravel())))
    err, neg_eig = sim.decomp.max_each(np.array([err, neg_eig]))
    row = {"kinetic_energy": sums[0], "max_density_error": err, "dt": sim.dt}
    if meta.n_wall_bodies:
        row["walls/force"] = sums[1:].reshape(meta.n_wall_bodies, 3)
    s = sim.spheres
    if s is not None:
        row["kinetic_energy"] += float(0.5 * np.sum(s.mass * np.sum(s.velocity ** 2, axis=1))
                                       + 0.5 * np.sum(s.inertia * np.sum(s.omega ** 2, axis=1)))
        for name, value in (("position", s.centre), ("velocity", s.velocity), ("angular_velocity", s.omega),
                            ("orientation", s.quat), ("force", s.force), ("torque", s.torque)):
            row[f"spheres/{name}"] = value
    if sim.polymer:
        row["min_conformation_eigenvalue"] = -neg_eig
    if sim.scene.shear is not None:  # the bulk rheometer: sigma and its parts (Simulation.stress)
        for name, value in sim.stress().items():
            row[f"stress/{name}"] = value
    return row


class ParticleFrames(Action):
    """A particle writer: H5MD frames of the selected fields on its trigger, at the start and at the end."""

    def __init__(self, path, sim, writer, meta, resume_step=None):
        self.path, self.last_step = path, None
        self.trigger = Every(time=writer.every or None, steps=writer.every_steps or None,
                             wall=writer.every_wall or None)
        self.file = H5MDFile(path, sim.decomp, meta, elements=writer.fields or None,
                             precision=writer.precision, resume_step=resume_step)
        if resume_step is not None:
            self.last_step = resume_step

    @property
    def frames(self):
        return len(self.file.frames)

    def __call__(self, sim):
        self.file.write_frame(sim.step_count, sim.t, particle_fields(sim))
        self.last_step = sim.step_count

    def finish(self, sim):
        if self.last_step != sim.step_count:  # the final state, on schedule or not
            self(sim)

    def close(self):
        self.file.close()


class BodyRows(Action):
    """The light per-body writer: a row of sphere state, wall forces and diagnostics every N steps, into
    the observables of its own H5MD file (``output.bodies_file``; independent of the particle frames)."""

    def __init__(self, path, sim, every_steps, meta, resume_step=None):
        self.path, self.meta, self.last_step = path, meta, resume_step
        self.file = H5MDFile(path, sim.decomp, meta, resume_step=resume_step, particles=False)
        self.trigger = Every(steps=every_steps)

    def __call__(self, sim):
        self.file.add_observables(sim.step_count, sim.t, body_observables(sim, self.meta))
        self.last_step = sim.step_count

    def finish(self, sim):
        if self.last_step != sim.step_count:
            self(sim)
        self.file.flush()


class LoadBalance(Action):
    """Every ``balance.every`` steps, `Simulation.rebalance` by the scene's rule; the log says when the edges
    move. Runs before the checkpoint of the same step, so a checkpoint holds the edges its rows were
    written with (a restart does not balance that step again)."""

    #: Phases that are mostly waiting on other ranks: left out of a rank's busy time (``by = "time"``).
    WAITING = ("migration", "ghost exchange", "reductions", "load balance")

    def __init__(self, sim, balance, log=True):
        self.balance, self.log = balance, log
        self.trigger = Every(steps=balance.every, at_start=False)
        self.busy0 = self.busy(sim)
        self.moves = 0

    def busy(self, sim):
        return sum(v for k, v in sim.timers.total.items() if k not in self.WAITING)

    def __call__(self, sim):
        b = self.balance
        busy = self.busy(sim)
        before, moved = sim.rebalance(b.by, b.relax, b.threshold, busy - self.busy0)
        self.busy0 = self.busy(sim)
        if moved:
            self.moves += 1
            if self.log:
                d = sim.decomp
                edges = "; ".join(f"{'xyz'[i]} " + ", ".join(f"{e:.4g}" for e in d.edges[i][1:-1])
                                  for i in range(3) if d.dims[i] > 1)
                logs.configure(d.comm).info(f"load balance at step {sim.step_count}: max/mean {b.by} "
                                            f"{before:.3f} > {b.threshold:g}; inner edges {edges}")


class Checkpoints(Action):
    """``checkpoint.h5``: every ``every`` of simulated time, every ``wall`` seconds, on SIGTERM or SIGUSR1
    (then the run stops), and at the end. Decided on every rank alike: the signal flags and rank 0's wall
    clock are summed over the ranks at every step (one small Allreduce); a signal is a stop request to the
    run's ``control`` (`run.control.RunControl`)."""

    def __init__(self, path, sim, every, wall, signals, files, scene_dict, control):
        self.path, self.signals, self.files, self.scene_dict = path, signals, files, scene_dict
        self.control = control
        self.time_trigger = Every(time=every, at_start=False) if every else None
        self.wall = wall or None
        self.wall_next = time.perf_counter() + wall if wall else None
        self.trigger = self
        self.last_step = None
        self.written = 0
        self.reason = None
        self.final_reason = None  # a guard's stop names itself in the last checkpoint
        self.stop_signal = None
        if self.time_trigger is not None and sim.step_count:  # a restart: the next multiple of every
            self.time_trigger.fired(sim)

    # the action is its own trigger
    def due(self, sim):
        wall_due = (self.wall_next is not None and sim.decomp.rank == 0
                    and time.perf_counter() >= self.wall_next)
        flags = sim.decomp.sum(np.array(self.signals.flags() + [int(wall_due)], dtype=np.int64))
        term, usr1, wall = (int(f) > 0 for f in flags)
        if term or usr1:
            self.stop_signal = CAUGHT[0] if term else CAUGHT[1]
            self.reason = name_of(self.stop_signal)
            self.control.request_stop(self.reason, self.stop_signal)
            return False  # the run stops; `finish` writes the last frame, then the checkpoint
        if wall:
            self.reason = "wall"
            return True
        if self.time_trigger is not None and sim.step_count > 0 and self.time_trigger.due(sim):
            self.reason = "time"
            return True
        return False

    def fired(self, sim):
        if self.time_trigger is not None:
            self.time_trigger.fired(sim)
        if self.wall is not None:
            self.wall_next = time.perf_counter() + self.wall

    def __call__(self, sim):
        for f in self.files:  # the observables up to this step are in the index before the checkpoint
            f.flush()
        write_checkpoint(sim, self.path, self.reason or "end", self.scene_dict)
        self.last_step = sim.step_count
        self.written += 1

    def finish(self, sim):
        if self.last_step != sim.step_count:
            if self.final_reason:
                self.reason = self.final_reason
            elif self.stop_signal is None:
                self.reason = "end"
            self(sim)


class Progress(Action):
    """A progress line every N steps (output.log_every) and at the last step; the end step is the run
    control's (it moves when the time step adapts)."""

    def __init__(self, control, trigger, first_step=0):
        self.control, self.trigger, self.t0 = control, trigger, time.perf_counter()
        self.first = self.last_step = first_step

    def __call__(self, sim):
        if sim.step_count == self.first:
            return
        wall = time.perf_counter() - self.t0
        end = self.control.end_step
        eta = wall / (sim.step_count - self.first) * (end - sim.step_count)
        logs.get().info(f"step {sim.step_count:7d}/{end}  t={sim.t:.5g}  dt={sim.dt:.3e}  "
                        f"wall={wall:8.1f}s  eta={eta:8.1f}s")
        self.last_step = sim.step_count

    def finish(self, sim):
        if self.last_step != sim.step_count:
            self(sim)


def default_actions(sim, control, out_dir, signals, log=True, resume_step=None, checkpoint_wall=None):
    """The actions of `sphve run`: the time-step control and the guards first (a violation stops the step
    before anything is written of it), the particle writers (``output`` and every ``[[writers]]`` entry),
    the per-body writer, with ``log`` the progress line, and the checkpoints last. ``control``: the run's
    `RunControl`; ``resume_step``: a restart appending to the files in ``out_dir`` (their frames up to it
    are kept)."""
    scene, out = sim.scene, sim.scene.output
    meta = output_meta(sim)
    files, _ = result_files(out_dir, scene)
    main = ParticleFrames(files[0], sim, out, meta, resume_step)
    actions = guard_actions(sim, control)
    actions += [main] + [ParticleFrames(f, sim, w, meta, resume_step)
                         for f, w in zip(files[1:], scene.writers, strict=True)]
    if out.bodies_every:
        actions.append(BodyRows(os.path.join(out_dir, out.bodies_file), sim, out.bodies_every, meta,
                                resume_step))
    if log:
        actions.append(Progress(control, Every(steps=out.log_every, at_start=False), sim.step_count))
    if scene.balance.every and sim.decomp.size > 1:
        actions.append(LoadBalance(sim, scene.balance, log))
    wall = out.checkpoint_wall if checkpoint_wall is None else checkpoint_wall
    actions.append(Checkpoints(os.path.join(out_dir, CHECKPOINT_FILE), sim, out.checkpoint_every, wall,
                               signals, [a.file for a in actions if hasattr(a, "file")],
                               scene_to_dict(scene), control))
    if resume_step is not None:  # what was due at the checkpoint's step has been written before it
        for a in actions:
            a.trigger.fired(sim)
    return actions


class RunResult(NamedTuple):
    """What `run_scene` returns: the simulation at its last step, the main particle file, and the signal
    number that stopped the run early (None when it ran to its end)."""

    sim: object
    path: str
    stop_signal: object


def run_scene(scene, comm, out_dir=".", t_end=None, max_steps=None, log=True, overwrite=False, restart=None,
              checkpoint_wall=None, max_memory=None):
    """Run `scene` on `comm`, writing its files into ``out_dir``; returns a `RunResult`.

    ``restart``: a checkpoint to continue from (its scene is ``scene``, with any time/output overrides);
    the files in ``out_dir`` are continued when the checkpoint lies there, else written anew. The
    result's ``stop_signal`` is set when SIGTERM or SIGUSR1 stopped the run early. The estimated memory
    is checked against ``max_memory`` (bytes) and the node's available memory before anything is
    allocated (`resources.check_memory`).
    """
    log_ = logs.configure(comm)
    check_memory(scene, comm.Get_size(), ranks_on_node(comm), max_memory)
    t_end = scene.time.t_end if t_end is None else t_end
    max_steps = max_steps if max_steps is not None else (scene.time.max_steps or None)
    append = False
    keep = ()
    if restart is not None:
        _, paths = result_files(out_dir, scene)
        append = os.path.realpath(os.path.dirname(restart)) == os.path.realpath(out_dir)
        keep = paths if append else ()
    path = prepare_output(comm, out_dir, scene, overwrite, keep)
    if restart is not None:
        sim = Simulation.from_checkpoint(restart, scene, comm)
    else:
        sim = Simulation(scene, comm)
        sim.initialise()
    control = RunControl(t_end, max_steps)
    control.start(sim)
    nsteps = control.end_step
    past = overshoot(sim, t_end, nsteps)
    if past is not None and nsteps - sim.step_count == 1:
        raise TimeStepError(f"time.dt = {sim.dt:.6g} is longer than the time left, t_end - t = "
                            f"{t_end - sim.t:.6g} (time.t_end = {t_end:.6g}): the one step would end "
                            f"{past:.4g} past it; give a smaller time.dt or a later time.t_end")
    if restart is not None and nsteps <= sim.step_count:
        raise CheckpointError(f"--restart {restart}: the checkpoint is at step {sim.step_count} "
                              f"(t = {sim.t:.6g}), already at the end (step {nsteps}): give a later --t-end "
                              "or --max-steps")
    n_total = sim.n_total()
    if log:
        d = sim.decomp
        how = (f"restart from {restart} at step {sim.step_count} (t = {sim.t:.6g}); " if restart else "")
        log_.info(f"sphve {scene.name}: {how}{model_line(scene)}; {n_total} particles on {d.size} rank(s), "
                  f"dims {d.dims}, polymer={'yes' if sim.polymer else 'no'}, "
                  f"walls={'yes' if scene.walls else 'no'}, spheres={len(scene.spheres)}, "
                  f"parallel HDF5={'yes' if parallel_hdf5_available() else 'no'}")
        log_.info(sim.timestep.describe() if restart is None else f"dt = {sim.dt:.6e} (from the checkpoint)")
        if short_range_line(sim):
            log_.info(short_range_line(sim))
        for note in scene_warnings(scene):
            log_.warning(note)
        if past is not None:
            log_.warning(f"time.dt = {sim.dt:.6g} does not divide the time left to time.t_end = {t_end:.6g}: "
                         f"the last step ends at t = {t_end + past:.6g}, {past:.4g} past it")
    with StopSignals() as signals:
        actions = default_actions(sim, control, out_dir, signals, log, resume_step=sim.step_count if append
                                  else None, checkpoint_wall=checkpoint_wall)
        ck = actions[-1]
        try:
            advance(sim, control, actions)
        except GuardViolation as exc:
            # the last frame and the state that broke, beside (never over) the last good checkpoint
            ck.path = os.path.join(out_dir, GUARD_CHECKPOINT)
            ck.final_reason = f"guard {exc.guard}"
            for a in actions:
                a.finish(sim)
            exc.files = (path, ck.path)
            raise
        finally:
            for a in actions:
                a.close()
    if log:
        frames = ", ".join(f"{a.path} ({a.frames} frames)" for a in actions if isinstance(a, ParticleFrames))
        log_.info(f"wrote {frames}; checkpoint {ck.path} at step {sim.step_count}")
    return RunResult(sim, path, control.stop_signal)
