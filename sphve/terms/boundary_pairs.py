"""The fluid-boundary pair term: walls and spheres through the Morris no-slip velocity (Eq. 1, 5, 7)."""

from ..physics.boundary import BoundaryCells, PolymerRows, Rows, boundary_pairs


class BoundaryPairs:
    """Registered when a scene has walls or spheres; adds to the fluid's pair sums and keeps the reaction
    on every sorted boundary particle (``work.sf``) for the rigid-body coupling."""

    phase = "boundary pairs"
    uses = ("halo", "rows", "fac", "taud2")

    def pairs(self, sim, work):
        coef, rows, f, b = sim.coef, work.rows, work.fcols, work.bcols
        spheres = sim.spheres
        nb = len(b.perm) if spheres is not None else 0
        work.sf = sim.scratch.array("sf", (sim.threads, nb, 3))
        cells = BoundaryCells(f.start, f.perm, b.start, b.perm, sim.grid.ncell, sim.grid.k, work.n)
        ext = Rows(work.halo.x, rows["v"], rows["kind"], rows["body"])
        poly = PolymerRows(work.taud2, rows["c"]) if coef.polymer else None
        sph = spheres.table() if spheres is not None else None
        work.wf = sim.scratch.array("wf", (sim.threads, 2 * len(sim.scene.walls), 3))
        boundary_pairs(work.pair_sums(), work.sf, work.wf, cells, ext, work.fac, poly, coef.pair, coef.walls,
                       sph)
        work.release()
