"""The one loop every run goes through (`advance`), and the guarded form the validation cases and the
stability matrix use (`advance_guarded`: the time-step control and the guards of `sphve run`)."""

from .actions import EachStep
from .control import RunControl


def advance(sim, control, actions=()):
    """Step ``sim`` until ``control`` says the run is done, calling every action whose trigger is due (at
    the start and after each step), then let each finish (the last frame, the checkpoint). A guard's
    `guards.GuardViolation` propagates from the step that broke; closing is the caller's."""

    def due():
        for a in actions:
            if a.trigger.due(sim):
                a(sim)
                a.trigger.fired(sim)

    control.start(sim)
    due()
    while not control.done(sim):
        sim.step()
        due()
    for a in actions:
        a.finish(sim)
    return control


def guard_actions(sim, control, guards=None):
    """The actions of `sphve run` that watch the step: the time-step control, then the guards (when the
    scene enables them; ``guards`` true or false overrides the scene)."""
    from .guards import StepGuards, TimeStepControl

    out = [TimeStepControl(sim, control)]
    if sim.scene.guards.enabled if guards is None else guards:
        out.append(StepGuards(sim))
    return out


def advance_guarded(sim, t_end=None, steps=None, until=None, each=None, every=1):
    """Advance ``sim`` as `sphve run` would, under its time-step control and guards: to time ``t_end``, by
    ``steps`` steps, or until ``until(sim)``, whichever comes first, calling ``each(sim)`` after every
    ``every`` steps. A smoke run's cap raises `smoke.SmokeStop` (a validation case's smoke row)."""
    from .guards import GuardViolation

    max_steps = None if steps is None else sim.step_count + steps
    control = RunControl(t_end, max_steps, until, smoke_cap=False)
    actions = guard_actions(sim, control)
    if each is not None:
        actions.append(EachStep(each, every))
    try:
        return advance(sim, control, actions)
    except GuardViolation as exc:  # what a result row states of the run a guard stopped (collective)
        from ..validation.report import run_fields

        exc.summary = {**run_fields(sim), "t": sim.t}
        raise
