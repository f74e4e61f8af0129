"""The vectorisable tanh of the Savage-Hutter switch against the C library's."""

import math

import numba as nb
import numpy as np
import pytest

from landlab_granularflow.rheology._tanh import tanh


@nb.njit(cache=True, error_model="numpy")
def _tanh_of_array(x, out):
    for i in range(x.size):
        out[i] = tanh(x[i])


def _ulps(values, reference):
    return np.abs(values - reference) / np.spacing(np.abs(reference))


def test_tanh_within_four_ulp_of_the_c_library():
    rng = np.random.default_rng(7)
    x = np.concatenate(
        [
            rng.uniform(-25.0, 25.0, 200_000),
            rng.uniform(-1.0, 1.0, 100_000),
            np.copysign(10.0 ** rng.uniform(-300.0, 0.0, 100_000), rng.uniform(-1, 1, 100_000)),
            # around the reduction's switch points k ln 2 / 2 and the cap
            np.repeat(np.arange(1, 58) * math.log(2.0) / 4.0, 3)
            + np.tile([-1e-12, 0.0, 1e-12], 57),
            [19.06, 19.1, 20.0, 20.0 + 1e-9, 700.0, 5e-324],
        ]
    )
    values = np.empty_like(x)
    _tanh_of_array(x, values)
    ulps = _ulps(values, np.tanh(x))
    assert ulps.max() <= 4.0
    assert np.median(ulps) == 0.0


@pytest.mark.parametrize(
    "x, expected", [(0.0, 0.0), (np.inf, 1.0), (-np.inf, -1.0), (25.0, 1.0), (-25.0, -1.0)]
)
def test_tanh_special_values(x, expected):
    assert tanh(x) == expected


def test_tanh_keeps_the_sign_of_zero_and_propagates_nan():
    assert math.copysign(1.0, tanh(-0.0)) == -1.0
    assert math.isnan(tanh(math.nan))
