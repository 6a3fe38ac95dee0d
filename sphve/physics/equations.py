"""Each term of the paper's Eq. 1 and of the velocity gradient of Eq. 5, written once, for one pair.

Inlined into both pair loops (the vectorised fluid-fluid loop of `rates` and the fluid-boundary pass of
`boundary`); in a fluid-boundary pair the boundary particle takes the fluid particle's d, P and tau
(physics.md 3.3), so the same functions serve with j's factors set to i's. Notation for pair (i, j):
r = r_i - r_j, fw = W'(|r|)/|r| (<= 0), so W' e_ij = fw r; v = v_i - v_j; id2 = 1/d^2.
"""

from numba import njit


@njit(inline="always", cache=True)
def pressure(pd2_i, pd2_j):
    """Eq. (1), pressure: the coefficient of W' e_ij in -(P_i/d_i^2 + P_j/d_j^2) W' e_ij."""
    return -(pd2_i + pd2_j)


@njit(inline="always", cache=True)
def hu_adams(visc, id2_i, id2_j, rx, ry, rz, vx, vy, vz, rinv2):
    """Eq. (1), viscous (paper, Hu & Adams): the coefficient of W' e_ij in
    (D+2) eta_s (1/d_i^2 + 1/d_j^2) (e.v)/r W' e_ij; visc = (D+2) eta_s. A central force."""
    return visc * (id2_i + id2_j) * (rx * vx + ry * vy + rz * vz) * rinv2


@njit(inline="always", cache=True)
def morris(eta_s, id2_i, id2_j, fw):
    """Eq. (1), viscous in Morris et al. (1997)'s form: the coefficient of v in
    eta_s (1/d_i^2 + 1/d_j^2) v W'/r (not central: an option in the fluid, sphve's default at boundaries)."""
    return eta_s * (id2_i + id2_j) * fw


@njit(inline="always", cache=True)
def polymer(a0, a1, a2, a3, a4, a5, gx, gy, gz):
    """Eq. (1), polymer: (tau_i/d_i^2 + tau_j/d_j^2) . W' e_ij, with the summed stress factors a0..a5
    (xx, xy, xz, yy, yz, zz) and g = W' e_ij."""
    return (a0 * gx + a1 * gy + a2 * gz,
            a1 * gx + a3 * gy + a4 * gz,
            a2 * gx + a4 * gy + a5 * gz)


@njit(inline="always", cache=True)
def gradient(vx, vy, vz, gx, gy, gz):
    """Eq. (5), velocity gradient: the pair's v (x) W' e_ij (row-major 3x3); kappa_i = -sum_j (1/d_j) of it.
    v_ji (x) e_ji = v_ij (x) e_ij, so j takes the same product times 1/d_i."""
    return (vx * gx, vx * gy, vx * gz, vy * gx, vy * gy, vy * gz, vz * gx, vz * gy, vz * gz)
