"""Discrete moments of the viscous operators on a simple cubic lattice (why Poiseuille errs ~3%).

For u_x = z^2 (u_zz = 2) the continuum limit of both operators below is exactly 1 (times nu u_zz).
On the lattice at h = r_cut/3 the sums differ from the integrals: the paper's Hu-Adams (D+2) form
(Eq. 1) involves a fourth-order angular moment of W' and comes out about 2.8% low at r_cut = 4 dx,
while Morris's (1997) form, a second-order moment, is within 0.04%. Run
`python -m sphve.validation.lattice_moments` to print them.
"""

import numpy as np

from ..core.kernel import dw_quintic, kernel_constants, w_quintic


def _lattice(r_cut, dx):
    n = int(np.ceil(r_cut / dx)) + 1
    k = np.arange(-n, n + 1)
    g = np.stack(np.meshgrid(k, k, k, indexing="ij"), -1).reshape(-1, 3) * dx
    return g


def viscous_coefficients(r_cut=4.0, dx=1.0):
    """(Hu-Adams, Morris) discrete u_zz coefficients of the viscous operator, 1 in the continuum."""
    h, hinv, wn, dwn = kernel_constants(r_cut)
    g = _lattice(r_cut, dx)
    r = np.linalg.norm(g, axis=1)
    d = sum(w_quintic(x, hinv, wn) for x in r)  # number density, self included
    keep = (r > 0) & (r < r_cut)
    g, r = g[keep], r[keep]
    dw = np.array([dw_quintic(x, hinv, dwn) for x in r])
    e = -g / r[:, None]  # e_ij for i at the origin
    vij = -g[:, 2] ** 2  # u_i - u_j with u_x = z^2
    vol = dx**3
    hu_adams = 5.0 * (2.0 / d**2) * np.sum(e[:, 0] * vij / r * dw * e[:, 0]) / vol / 2.0
    morris = (2.0 / d**2) * np.sum(dw / r * vij) / vol / 2.0
    return hu_adams, morris


if __name__ == "__main__":
    for rc in (3.0, 4.0, 5.0):
        ha, mo = viscous_coefficients(rc)
        print(f"r_cut = {rc:g} dx: Hu-Adams (D+2) coefficient {ha:.4f}, Morris coefficient {mo:.4f}")
