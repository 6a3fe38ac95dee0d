"""Morris et al. (1997) no-slip: the relative velocity a fluid particle sees from a boundary particle."""

from numba import njit


@njit(inline="always", cache=True)
def wall_relative_velocity(xi, xj, vi, point, normal, vw, cap):
    """v_A - v_B = beta (v_A - v_w), beta = 1 + min(cap, d_B/d_A) (cap 0.5 in Morris 1997; Sec. II.B).

    beta = 1 if A has entered the wall (d_A <= 0).
    """
    da = (xi[0] - point[0]) * normal[0] + (xi[1] - point[1]) * normal[1] + (xi[2] - point[2]) * normal[2]
    if da <= 0.0:
        beta = 1.0
    else:
        db = (point[0] - xj[0]) * normal[0] + (point[1] - xj[1]) * normal[1] + (point[2] - xj[2]) * normal[2]
        ratio = db / da
        if ratio > cap:
            ratio = cap
        elif ratio < -cap:
            ratio = -cap
        beta = 1.0 + ratio
    return beta * (vi[0] - vw[0]), beta * (vi[1] - vw[1]), beta * (vi[2] - vw[2])
