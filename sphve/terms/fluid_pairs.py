"""The fluid-fluid pair term: Eq. 1 (pressure, viscous, polymer) and Eq. 5's velocity gradient."""

import numpy as np

from ..physics.rates import FluidInputs, add_sums, check_buffer, fluid_pairs, sorted_inputs, take_ghost_sums


class FluidPairs:
    """Every scene's first pair term; it zeroes the pair sums that later terms add to."""

    phase = "forces"
    uses = ("rows", "fac", "taud2")

    def pairs(self, sim, work):
        """Gather the sorted inputs, free what later terms do not need, run the vectorised kernel."""
        cols, coef, sc = work.fcols, sim.coef, sim.scratch
        check_buffer(cols.table)
        nf = len(cols.perm)
        S = sc.array("S", (6, nf)) if coef.polymer else None
        gathered = sc.array("inputs", (6, nf))
        sorted_inputs(cols.perm, work.rows["v"], work.fac, work.taud2, gathered, S)
        inp = FluidInputs(*gathered)  # contiguous row views
        work.release()
        mvisc = coef.pair.eta_s if coef.fluid_morris else None  # None: the paper's Hu-Adams term
        sums = work.pair_sums()
        fluid_pairs(cols.table, cols.pos, inp, S, coef.pair, mvisc, sums)
        if work.reverse is not None:
            with sim.timers("ghost exchange"):
                send_ghost_sums_home(*work.reverse, sums, cols.perm)


def send_ghost_sums_home(halo, both, sums, fperm):
    """Under the owned-ghost rule: each ghost row's share of the pairs evaluated here, summed onto its owner's
    row through the halo's reverse exchange (`Halo.put_with`, in place in ``sums``: no (rows, 12) copy); the
    ghost rows of ``sums`` are left zero; the rows flagged in ``both`` (or None) keep theirs: their owners
    evaluate those pairs themselves."""
    where = np.full(halo.n_total, -1, np.int64)  # row -> sorted fluid index (-1: a boundary particle)
    where[fperm] = np.arange(fperm.shape[0])
    if both is not None:
        where[both] = -1
    halo.put_with(lambda start, count: take_ghost_sums(sums, where, start, count),
                  lambda rows, values: add_sums(sums, where, rows, values))
