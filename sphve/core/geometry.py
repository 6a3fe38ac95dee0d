"""Periodic geometry in one place: minimum images and wrapping, in numpy and numba forms.

The description is `decomposition`'s: a box of lengths L (box_length) from box_lo, per-axis periodic flags,
and under Lees-Edwards shear (`decomposition.LeesEdwards`, flow x, gradient z as sphve uses it) the offset
along x of the images one box up z and their velocity jump along x (`Decomposition.shear_offset`,
`LeesEdwards.jump`). An image k boxes up z sits at x + k L_z e_z + k offset e_x and moves k jump faster
along x, so every function here wraps z first. `decomposition` wraps the fluid rows; these serve the
spheres, their boundary particles, the short-range pairs, the guards and the post-processing.
"""

import numpy as np
from numba import njit


def minimum_image(dr, box_length, periodic, offset=0.0, counts=False):
    """Wrap separation vectors dr (N, 3) into [-L/2, L/2) along the periodic directions; others unchanged.

    Under Lees-Edwards shear (flow x, gradient z) the image k box lengths up z also slides by k ``offset``
    along x, so z is wrapped first; with ``counts`` also returns k per row (the partner's image velocity is
    its own plus k jump along x)."""
    dr = np.array(dr, dtype=np.float64)
    k = np.zeros(dr.shape[:-1])
    if box_length is None or periodic is None:
        return (dr, k) if counts else dr
    box = np.asarray(box_length, dtype=np.float64)
    per = np.asarray(periodic, dtype=bool)
    if per[2]:
        k = np.floor(dr[..., 2] / box[2] + 0.5)
        dr[..., 2] -= k * box[2]
        dr[..., 0] -= k * offset
    for d in (0, 1):
        if per[d]:
            dr[..., d] -= box[d] * np.floor(dr[..., d] / box[d] + 0.5)
    return (dr, k) if counts else dr


def wrap_periodic(pos, periodic, box_lo, box_length, offset=0.0, vel=None, jump=0.0):
    """Positions (N, 3) wrapped into [lo, lo + L) along the periodic axes; the others unchanged. Under
    Lees-Edwards shear a row that crosses the z boundary k times also moves by -k ``offset`` along x and its
    velocity row in ``vel`` (in place, if given) by -k ``jump``, as `decomposition` wraps the fluid."""
    pos = np.array(pos, dtype=np.float64)
    if periodic[2] and (offset or jump):
        k = np.floor((pos[:, 2] - box_lo[2]) / box_length[2])
        pos[:, 0] -= k * offset
        if vel is not None:
            vel[:, 0] -= k * jump
    return np.where(periodic, box_lo + np.mod(pos - box_lo, box_length), pos)


@njit(cache=True)
def nearest_image(d, box_length, periodic, offset):
    """The minimum-image vector of d = c_i - c_j (3,) along the periodic axes, and the number k of box
    lengths up z of j's image: under Lees-Edwards shear that image also slides by k ``offset`` along x (so
    z is wrapped first) and moves with k jump along x."""
    out = d.copy()
    up = 0.0
    if periodic[2]:
        up = np.floor(out[2] / box_length[2] + 0.5)
        out[2] -= box_length[2] * up
        out[0] -= offset * up
    for k in range(2):
        if periodic[k]:
            out[k] -= box_length[k] * np.floor(out[k] / box_length[k] + 0.5)
    return out, up


@njit(inline="always", cache=True)
def image_of_centre(xj, centre, box_length, periodic, offset):
    """The periodic image of a sphere centre nearest to its boundary particle at xj (|xj - R| < a < L/2), and
    k, the number of box lengths it lies up z: under Lees-Edwards shear (``offset`` along x of an image one
    box up z; 0 without shear) that image also slides by k offset and moves with k jump along x."""
    rx = centre[0]
    ry = centre[1]
    rz = centre[2]
    k = 0.0
    if periodic[2]:
        k = np.floor((xj[2] - rz) / box_length[2] + 0.5)
        rz += box_length[2] * k
        rx += offset * k
    if periodic[0]:
        rx += box_length[0] * np.floor((xj[0] - rx) / box_length[0] + 0.5)
    if periodic[1]:
        ry += box_length[1] * np.floor((xj[1] - ry) / box_length[1] + 0.5)
    return rx, ry, rz, k
