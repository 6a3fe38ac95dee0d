"""Load balance: move the subdomain edges of each split direction so that every rank carries the same load.

The process grid is a tensor product (one edge list per direction), so each split direction is balanced on
its marginal load: the loads of all rows are binned along the direction, summed over ranks (one Reduce to
rank 0), and the new edges are the quantiles of the cumulative load, relaxed towards from the old edges
(``relax`` in (0, 1]: 1 jumps to the target) and kept at least ``ghost_width`` apart. Rank 0 decides and
broadcasts, so every rank holds bit-identical edges. Physics-free: a load is any non-negative weight per row
(1 per particle, or a rank's measured step time shared over its rows).
"""

import numpy as np
from mpi4py import MPI

from .layout import DecompositionError

#: Bins per subdomain of the load histogram along a split direction: edges land within
#: width / BINS_PER_RANK of the exact quantile (linear interpolation inside a bin does better still).
BINS_PER_RANK = 256


def rank_loads(decomp, weight):
    """The total load of every rank (rank order), from this rank's per-row weights (one Allgather)."""
    total = np.array([float(np.sum(weight))])
    out = np.empty(decomp.size)
    with decomp.stats.collective(8, decomp.comm):
        decomp.comm.Allgather(total, out)
    return out


def imbalance(loads):
    """max/mean of the rank loads (1 = perfect balance; 2 = the busiest rank carries twice the mean)."""
    loads = np.asarray(loads, dtype=np.float64)
    mean = loads.mean()
    return float(loads.max() / mean) if mean > 0 else 1.0


def _spaced(edges, lo, hi, gap):
    """Edges lo = e_0 < e_1 < ... < e_P = hi with every e_{k+1} - e_k >= gap, moved as little as possible
    (a forward pass pushes up, a backward pass pulls down; feasible since (hi - lo)/P >= gap)."""
    e = np.array(edges, dtype=np.float64)
    e[0], e[-1] = lo, hi
    for k in range(1, len(e) - 1):
        e[k] = max(e[k], e[k - 1] + gap)
    for k in range(len(e) - 2, 0, -1):
        e[k] = min(e[k], e[k + 1] - gap)
    return e


def quantile_edges(hist, lo, hi, parts):
    """Edges that cut the load histogram ``hist`` over [lo, hi) into ``parts`` equal shares (linear inside
    a bin); an empty histogram gives equal widths."""
    cum = np.concatenate([[0.0], np.cumsum(hist, dtype=np.float64)])
    total = cum[-1]
    bins = np.linspace(lo, hi, len(hist) + 1)
    if not total > 0:
        return np.linspace(lo, hi, parts + 1)
    targets = total * np.arange(1, parts) / parts
    inner = np.interp(targets, cum, bins)  # cum is non-decreasing: the first crossing of each share
    return np.concatenate([[lo], inner, [hi]])


def balanced_edges(decomp, x, weight=None, relax=1.0):
    """New edge lists (one array per direction) that even out the load of rows at positions ``x`` (N, 3)
    with per-row ``weight`` (default 1); directions with one rank keep [lo, hi]. Collective."""
    if not 0 < relax <= 1:
        raise DecompositionError(f"relax must be in (0, 1], got {relax}")
    x = np.asarray(x, dtype=np.float64).reshape(-1, 3)
    w = np.ones(len(x)) if weight is None else np.asarray(weight, dtype=np.float64).reshape(-1)
    if w.shape[0] != x.shape[0]:
        raise DecompositionError(f"weight has {w.shape[0]} rows, positions have {x.shape[0]}")
    if len(w) and not (np.all(np.isfinite(w)) and w.min() >= 0):
        raise DecompositionError("weights must be finite and >= 0")
    split = [d for d in range(3) if decomp.dims[d] > 1]
    hists = []
    for d in split:
        nb = BINS_PER_RANK * decomp.dims[d]
        col = np.clip((x[:, d] - decomp.lo[d]) / decomp.length[d], 0.0, np.nextafter(1.0, 0.0))
        hists.append(np.bincount((col * nb).astype(np.int64), weights=w, minlength=nb))
    local = np.concatenate(hists) if hists else np.zeros(0)
    total = np.empty_like(local)
    with decomp.stats.collective(local.nbytes, decomp.comm):
        decomp.comm.Reduce(local, total, op=MPI.SUM, root=0)
    edges = [e.copy() for e in decomp.edges]
    if decomp.rank == 0:
        start = 0
        for d, h in zip(split, hists, strict=True):
            lo, hi, parts = decomp.lo[d], decomp.hi[d], decomp.dims[d]
            target = quantile_edges(total[start:start + len(h)], lo, hi, parts)
            start += len(h)
            moved = decomp.edges[d] + relax * (target - decomp.edges[d])
            edges[d] = _spaced(moved, lo, hi, decomp.ghost_width)
    flat = np.concatenate(edges)
    with decomp.stats.collective(flat.nbytes, decomp.comm):
        decomp.comm.Bcast(flat, root=0)
    out, start = [], 0
    for d in range(3):
        out.append(flat[start:start + decomp.dims[d] + 1].copy())
        start += decomp.dims[d] + 1
    return out
