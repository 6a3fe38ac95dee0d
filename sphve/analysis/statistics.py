"""Block averages of a time series: the mean and its standard error from the spread of block means, the
error estimate for correlated samples that `sphve post --rheology` and the suspension cases report."""

import numpy as np


def block_means(samples, blocks=5):
    """The means of ``blocks`` contiguous blocks of ``samples`` (fewer if there are fewer samples), as the
    block errors here and in the rheometer's paired ratio use them."""
    samples = np.asarray(samples, dtype=np.float64)
    nb = min(blocks, len(samples))
    return np.array([b.mean() for b in np.array_split(samples, nb)]) if nb else np.zeros(0)


def block_average(samples, blocks=5):
    """(mean, standard error) of ``samples`` from ``blocks`` contiguous block means (fewer if there are
    fewer samples); the error is NaN with fewer than two blocks and both are NaN without samples."""
    means = block_means(samples, blocks)
    nb = len(means)
    if nb == 0:
        return float("nan"), float("nan")
    err = float(means.std(ddof=1) / np.sqrt(nb)) if nb > 1 else float("nan")
    return float(means.mean()), err
