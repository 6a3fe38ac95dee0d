"""The update of the modified velocity Verlet step (physics.md 7.1) as one threaded axpy kernel."""

from numba import njit, prange


@njit(cache=True, parallel=True)
def advance(y, h, rate):
    """y += h * rate, row by row in parallel (half kicks of v and c, the drift of x); no temporaries."""
    for i in prange(y.shape[0]):
        for m in range(y.shape[1]):
            y[i, m] += h * rate[i, m]
