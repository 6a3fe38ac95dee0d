"""Block averages (reference: hand-computed block means of a constructed series)."""

import math

import numpy as np

from sphve.analysis.statistics import block_average


def test_block_average_of_known_blocks():
    # five blocks of four equal samples: block means 1..5, mean 3, error std(1..5, ddof 1)/sqrt(5) = 1/sqrt(2)
    mean, err = block_average(np.repeat([1.0, 2.0, 3.0, 4.0, 5.0], 4), 5)
    assert mean == 3.0 and abs(err - 1 / math.sqrt(2)) < 1e-15


def test_block_average_with_too_few_samples():
    mean, err = block_average([2.0], 5)
    assert mean == 2.0 and math.isnan(err)
    assert all(math.isnan(v) for v in block_average([], 5))
