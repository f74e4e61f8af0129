"""What single-precision storage (``dtype="float32"``) costs on the verification cases.

The arithmetic stays double; the stored state is rounded to about seven
digits every step. The bounds asserted here are the measured losses with a
margin (``benchmarks/README.md`` has the table), so a change that makes
float32 worse fails.
"""

import numpy as np
import pytest

from landlab_granularflow import ShallowGranularFlow
from tests.helpers import centre_line
from tests.helpers import channel
from tests.helpers import last_crossing
from tests.helpers import second_moment_length
from tests.helpers import set_core
from tests.verification.test_dam_breaks import ritter_depth
from tests.verification.test_invariants import bumpy_box


def ritter(dtype, dx=0.05):
    grid = channel(-15.0, 15.0, dx)
    set_core(grid, lambda x, y: np.where(x < 0.0, 1.0, 0.0))
    flow = ShallowGranularFlow(
        grid,
        rheology="hydraulic",
        basal_friction_angle=0.0,
        reference_slope=0.0,
        options={"dtype": dtype},
    )
    flow.run_one_step(1.0)
    return centre_line(grid)


def savage_hutter_cap(dtype, dx=0.1):
    grid = channel(-25.0, 100.0, dx)
    set_core(grid, lambda x, y: 1.0 - (x / 20.0) ** 2)
    flow = ShallowGranularFlow(
        grid,
        rheology="savage_hutter",
        basal_friction_angle=25.0,
        internal_friction_angle=35.0,
        reference_slope=35.0,
        options={"dtype": dtype},
    )
    flow.run_one_step(5.0)
    x, h = centre_line(grid)
    centre = np.sum(h * x) / np.sum(h)
    return centre, second_moment_length(x, h, centre), h.max()


def test_float32_dam_break_matches_float64():
    (x, single), (_, double) = ritter("float32"), ritter("float64")
    assert np.abs(single - double).max() < 1e-5  # measured 1.1e-6
    error = np.sum(np.abs(single - ritter_depth(x, 1.0))) * 0.05
    reference = np.sum(np.abs(double - ritter_depth(x, 1.0))) * 0.05
    assert error == pytest.approx(reference, rel=1e-3)
    assert last_crossing(x, single, 0.1) == pytest.approx(
        last_crossing(x, double, 0.1), abs=1e-4
    )


def test_float32_savage_hutter_cap_loses_about_two_percent():
    # The divergence switch of width 1e-3 /s reads velocity gradients of the
    # order of the float32 rounding of u over a cell (1e-4 /s at 10 m/s), so
    # K near the cap's ends is noisy and the cap spreads more.
    single = savage_hutter_cap("float32")
    double = savage_hutter_cap("float64")
    assert single[0] == pytest.approx(double[0], rel=1e-3)  # the centre of mass: any K
    assert single[1] == pytest.approx(double[1], rel=0.03)  # measured +1.5 %
    assert single[2] == pytest.approx(double[2], rel=0.04)  # measured -2.2 %


def test_float32_mass_on_a_dem():
    changes = {}
    depths = {}
    for dtype in ("float32", "float64"):
        grid = bumpy_box()
        flow = ShallowGranularFlow(
            grid, rheology="savage_hutter", basal_friction_angle=10.0, options={"dtype": dtype}
        )
        volume = flow.total_volume
        flow.run_one_step(2.5)
        changes[dtype] = abs(flow.total_volume / volume - 1.0)
        depths[dtype] = grid.at_node["granular_flow__depth"]
    assert changes["float64"] < 1e-13
    assert changes["float32"] < 1e-7  # measured 6.8e-9
    assert np.abs(depths["float32"] - depths["float64"]).max() < 1e-4  # measured 6.5e-6
