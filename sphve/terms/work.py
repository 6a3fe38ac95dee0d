"""What the terms of one rate evaluation share (`PairWork`), freed entry by entry as they finish."""

#: The entries a term may declare in ``uses``; `PairWork.release` drops those no later term needs.
SHARED = ("halo", "rows", "fac", "taud2")


class PairWork:
    """The ghost-extended fields, cell columns, stress factors and pair sums of one rate evaluation.

    Entries: ``halo`` (the `decomposition.Halo`), ``rows`` (ghost-extended fields by name), ``fcols`` and
    ``bcols`` (fluid and boundary `neighbours.Columns`; bcols None without boundaries), ``fac``
    (`rates.Factors`), ``taud2`` (tau/d^2 per row, None without a polymer), ``sums`` (per-thread pair sums
    over the sorted fluid, see `pair_sums`), ``sf`` (per-thread reactions on the sorted boundary particles),
    ``n`` (owned rows) and ``reverse`` (the halo without positions and the rows flagged to keep both sides,
    to send the ghosts' shares home under the owned-ghost rule of `core.pair_rule`; None otherwise).
    `release` drops the shared inputs no later term uses, so the pass's memory peak stays low (a periodic
    box frees its ghost fields before its only pair kernel runs).
    """

    def __init__(self, **entries):
        self.__dict__.update(entries)
        self._pending = []  # the ``uses`` of the pair terms still to release, in order

    def pair_sums(self):
        """The per-thread pair sums, allocated (from the scratch buffers) on first use; the first pair term
        zeroes them."""
        if self.sums is None:
            self.sums = self.scratch.array("sums", self.sums_shape)
        return self.sums

    def schedule(self, terms):
        """Record the pair terms that will run, in order."""
        self._pending = [set(t.uses) for t in terms]

    def release(self):
        """Called by each pair term once it no longer needs its inputs: drop what no later term uses."""
        if self._pending:
            self._pending.pop(0)
        later = set().union(*self._pending)
        for name in SHARED:
            if name not in later:
                setattr(self, name, None)
