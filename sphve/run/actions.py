"""What a run does between its steps: actions on triggers (`triggers.Every`), each called when due, then
finished at the end (last frame, last checkpoint) and closed."""

from .triggers import Every


class Action:
    """The base of every run action: ``trigger`` says when it is due; ``finish`` (at the end of the run)
    and ``close`` (always, after it) do nothing unless a writer needs them."""

    trigger = None

    def __call__(self, sim):
        raise NotImplementedError

    def finish(self, sim):
        pass

    def close(self):
        pass


class EachStep(Action):
    """Call ``func(sim)`` after every ``every`` steps (a case's samples of its run)."""

    def __init__(self, func, every=1):
        self.func = func
        self.trigger = Every(steps=every, at_start=False)

    def __call__(self, sim):
        self.func(sim)
