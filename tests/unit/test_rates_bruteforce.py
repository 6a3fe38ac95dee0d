"""The cell-list pair kernels against a direct O(N^2) numpy evaluation of paper Eq. 1, 2 and 5.

Reference: the equations as printed (physics.md 1), summed over every particle pair and every
periodic image within r_cut, with the Neumann + Morris rules of physics.md 3.1/3.3 for wall pairs.
Agreement to round-off (1e-9 relative) shows the half stencil, the column segments and the ghost images
visit each pair exactly once.
"""

import itertools

import numpy as np
import pytest
from mpi4py import MPI

from sphve.core.kernel import dw_quintic, w_quintic
from sphve.core.lattice import splitmix_uniform
from sphve.core.simulation import Simulation
from sphve.core.state import FLUID
from sphve.scene import load_scene

BOX = {"domain": {"size": [0.7, 0.8, 0.9], "dx": 0.1, "jitter": 0.3},
       "fluid": {"eta": 0.3, "beta": 0.6, "relaxation_time": 0.2, "c_s": 5.0}, "time": {"t_end": 1.0}}
CHANNEL = {"domain": {"size": [0.8, 0.8, 0.9], "dx": 0.1, "jitter": 0.3},
           "fluid": {"eta": 0.3, "beta": 0.6, "relaxation_time": 0.2, "c_s": 5.0},
           "walls": {"normal": "z", "velocity_low": [-1, 0.5, 0], "velocity_high": [1, 0, 0]},
           "time": {"t_end": 1.0}}


def _brute(sim):
    p, fl, coef = sim.p, sim.scene.fluid, sim.coef
    x, v, kind, body = p["x"], p["v"], p["kind"], p["body"]
    n = len(x)
    L = sim.decomp.length
    images = [np.array(s) * L for s in itertools.product(*[(-1, 0, 1) if per else (0,) for per in
                                                            sim.scene.periodic])]
    rij = []
    for s in images:
        rij.append(x[:, None, :] - (x[None, :, :] + s))
    w = np.vectorize(w_quintic)
    d = np.zeros(n)
    for r in rij:
        rr = np.linalg.norm(r, axis=2)
        m = rr < sim.r_cut
        d += np.where(m, w(np.where(m, rr, 0.0), coef.hinv, coef.w_norm), 0.0).sum(axis=1)
    P = fl.c_s**2 * (sim.mass * d - fl.rho0)
    c = p.get("c")
    tau = None
    if c is not None:
        full = np.stack([c[:, [0, 1, 2]], c[:, [1, 3, 4]], c[:, [2, 4, 5]]], axis=1)
        tau = coef.modulus * (full - np.eye(3))
    acc = np.zeros((n, 3))
    kap = np.zeros((n, 3, 3))
    dwv = np.vectorize(dw_quintic, otypes=[float])
    for i in np.flatnonzero(kind == FLUID):
        for r in rij:
            rr = np.linalg.norm(r[i], axis=1)
            js = np.flatnonzero((rr < sim.r_cut) & (rr > 0))
            rr = rr[js]
            e = r[i, js] / rr[:, None]
            g = dwv(rr, coef.hinv, coef.dw_norm)
            wall = kind[js] != FLUID
            dj = np.where(wall, d[i], d[js])
            Pj = np.where(wall, P[i], P[js])
            vij = v[i] - v[js]
            if wall.any():  # Neumann copy + Morris artificial velocity (physics.md 3.1, 3.3)
                b = body[js[wall]]
                walls = coef.walls
                pt, nrm, vw = walls.point[b], walls.normal[b], walls.vel[b]
                da = np.einsum("k,jk->j", x[i], nrm) - np.einsum("jk,jk->j", pt, nrm)
                db = np.einsum("jk,jk->j", pt - x[js[wall]], nrm)
                da_f = np.where(da > 0, np.maximum(da, walls.floor[b]), 1.0)  # d_B / max(d_A, floor)
                cap = walls.cap[b]
                beta = np.where(da <= 0, 1.0, 1.0 + np.clip(db / da_f, -cap, cap))
                vij[wall] = beta[:, None] * (v[i] - vw)
            f = (-(P[i] / d[i] ** 2 + Pj / dj**2) * g)[:, None] * e
            ev = np.einsum("jk,jk->j", e, vij)
            # the fluid-fluid pairs take fluid.viscous_form, the wall pairs fluid.boundary_viscous_form
            morris = np.where(wall, fl.boundary_viscous_form == "morris", fl.viscous_form == "morris")
            # Morris: eta_s (1/d_i^2 + 1/d_j^2) v_ij W'/r
            fm = (fl.eta_s * (1 / d[i] ** 2 + 1 / dj**2) / rr * g)[:, None] * vij
            # Hu-Adams: (D+2) eta_s (1/d_i^2 + 1/d_j^2) (e.v_ij)/r W' e
            fh = (5 * fl.eta_s * (1 / d[i] ** 2 + 1 / dj**2) * ev / rr * g)[:, None] * e
            f += np.where(morris[:, None], fm, fh)
            if tau is not None:
                tj = np.where(wall[:, None, None], tau[i], tau[js])
                f += np.einsum("jab,jb->ja", tau[i] / d[i] ** 2 + tj / dj[:, None, None] ** 2, e) * g[:, None]
            acc[i] += f.sum(axis=0) / sim.mass
            kap[i] += -np.einsum("ja,jb->ab", vij * (g / dj)[:, None], e)
        acc[i] += sim.body_force
    cdot = None
    if c is not None:
        full = np.stack([c[:, [0, 1, 2]], c[:, [1, 3, 4]], c[:, [2, 4, 5]]], axis=1)
        rate = kap @ full + full @ np.transpose(kap, (0, 2, 1)) + (np.eye(3) - full) * coef.inv_lam
        rate[kind != FLUID] = 0
        cdot = rate[:, [0, 0, 0, 1, 1, 2], [0, 1, 2, 1, 2, 2]]
    return d, acc, cdot


CHANNEL_PAPER = {**CHANNEL, "model": "paper"}
MORRIS = {**CHANNEL, "fluid": {**CHANNEL["fluid"], "viscous_form": "morris"},
          "walls": {**CHANNEL["walls"], "ratio_cap": 1e9, "d_floor": 0.25}}


# a box closed along x and z (edges where the wall slabs meet; each corner particle takes its nearest plane)
CLOSED = {**CHANNEL, "domain": {**CHANNEL["domain"], "size": [0.9, 0.8, 0.9]},
          "walls": [CHANNEL["walls"], {"normal": "x", "velocity_low": [0, 0, 0.7],
                                       "velocity_high": [0, -0.3, 0], "ratio_cap": 0.5, "d_floor": 0.0}]}


# CHANNEL: the default model (Hu-Adams in the fluid, Morris's form at the walls, uncapped, floor dx/2);
# CHANNEL_PAPER: Hu-Adams everywhere, cap 0.5; MORRIS: Morris's form everywhere with another floor;
# CLOSED: two wall pairs with different no-slip keys
@pytest.mark.parametrize("scene", [BOX, CHANNEL, CHANNEL_PAPER, MORRIS, CLOSED],
                         ids=["periodic", "walls", "walls-paper", "morris-floor", "closed-x-z"])
def test_kernels_match_direct_sum(scene):
    sim = Simulation(load_scene(scene), MPI.COMM_SELF)
    gid = sim.p["gid"]
    fluid = sim.p["kind"] == FLUID
    sim.p["v"][fluid] = 0.5 * np.stack([splitmix_uniform(3 * gid + k, 3) for k in range(3)], axis=1)[fluid]
    sim.p["c"][:] += 0.1 * np.stack([splitmix_uniform(6 * gid + k, 4) for k in range(6)], axis=1)
    sim.p["c"][~fluid] = [1, 0, 0, 1, 0, 1]
    sim.evaluate_rates()  # migrates and reorders the arrays; compare afterwards in the new order
    d, acc, cdot = _brute(sim)
    m = sim.p["kind"] == FLUID
    assert np.max(np.abs(sim.p["d"][m] - d[m])) <= 1e-12 * np.max(d)
    assert np.max(np.abs(sim.p["a"] - acc)) <= 1e-9 * np.max(np.abs(acc))
    assert np.max(np.abs(sim.p["cdot"] - cdot)) <= 1e-9 * np.max(np.abs(cdot))
    assert np.max(np.abs(acc)) > 0 and np.max(np.abs(cdot)) > 0
