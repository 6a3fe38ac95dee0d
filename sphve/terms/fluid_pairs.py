"""The fluid-fluid pair term: Eq. 1 (pressure, viscous, polymer) and Eq. 5's velocity gradient."""

from ..physics.rates import FluidInputs, check_buffer, fluid_pairs, sorted_inputs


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
        fluid_pairs(cols.table, cols.pos, inp, S, coef.pair, mvisc, work.pair_sums())
