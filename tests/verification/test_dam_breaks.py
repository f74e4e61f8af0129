"""Ritter's dry dam break and the Mangeney et al. (2000) dam break on an incline.

Reference solutions: Ritter (1892), Z. VDI 36:947 (see SWASHES, Delestre et
al. 2013, doi:10.1002/fld.3741); Mangeney, Heinrich & Roche (2000), Pure
Appl. Geophys. 157:1081.
"""

import numpy as np
import pytest

from landlab_granularflow import ShallowGranularFlow
from tests.helpers import G
from tests.helpers import centre_line
from tests.helpers import channel
from tests.helpers import last_crossing
from tests.helpers import run_to
from tests.helpers import set_core


def ritter_depth(x, t, h0=1.0):
    c0 = np.sqrt(G * h0)
    xi = x / t
    return np.where(xi < -c0, h0, np.where(xi > 2 * c0, 0.0, (2 * c0 - xi) ** 2 / (9 * G)))


def ritter_run(dx, t=1.0):
    grid = channel(-15.0, 15.0, dx)
    set_core(grid, lambda x, y: np.where(x < 0.0, 1.0, 0.0))
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction_angle=0.0, reference_slope=0.0
    )
    flow.run_one_step(t)
    return centre_line(grid)


def test_ritter_fixed_point_and_front():
    x, h = ritter_run(0.05)
    # h(0, t) = 4 h0 / 9 for all t; x(h = 0.1 h0) = t c0 (2 - 3 sqrt(0.1)) = 3.2928 m.
    assert np.interp(0.0, x, h) == pytest.approx(4.0 / 9.0, abs=2e-3)
    assert last_crossing(x, h, 0.1) == pytest.approx(3.29282, abs=0.05)
    # the rarefaction head has reached -c0 t = -3.1321 m and no further
    assert np.interp(-3.0, x, h) < 0.999
    assert np.interp(-4.0, x, h) == pytest.approx(1.0, abs=1e-3)


def test_ritter_error_shrinks_with_refinement():
    errors = []
    for dx in (0.2, 0.1, 0.05):
        x, h = ritter_run(dx)
        errors.append(np.sum(np.abs(h - ritter_depth(x, 1.0))) * dx)
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # The solution has kinks (front, rarefaction head): first order in L1 is expected.
    assert errors[-1] < 0.1
    assert np.all(rates > 0.85), rates


THETA, DELTA = np.radians(30.0), np.radians(20.0)
C0 = np.sqrt(G * np.cos(THETA))
M = G * (np.sin(THETA) - np.cos(THETA) * np.tan(DELTA))


def mangeney_depth(x, t):
    rear = -C0 * t + 0.5 * M * t**2
    front = 2 * C0 * t + 0.5 * M * t**2
    fan = (2 * C0 - x / t + 0.5 * M * t) ** 2 / (9 * G * np.cos(THETA))
    return np.where(x <= rear, 1.0, np.where(x > front, 0.0, fan))


def mangeney_run(dx, times):
    grid = channel(-15.0, 20.0, dx)
    set_core(grid, lambda x, y: np.where(x < 0.0, 1.0, 0.0))
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction_angle=20.0, reference_slope=30.0
    )
    for t in run_to(flow, times):
        x, h = centre_line(grid)
        u = centre_line(grid, "granular_flow__x_velocity")[1]
        yield t, x, h.copy(), u.copy()


@pytest.mark.parametrize("dx", [0.1, 0.05])
def test_mangeney_front_and_profiles(dx):
    reference = {  # t: (x(h = 0.1 h0), h(0, t), u(0, t), reservoir speed m t)
        0.5: (1.7588, 0.51624, 2.54743, 0.9064),
        1.0: (3.9707, 0.59340, 3.15170, 1.8128),
        2.0: (9.7543, 0.76385, 4.36025, 3.6256),
    }
    for t, x, h, u in mangeney_run(dx, sorted(reference)):
        x_front, h_0, u_0, u_res = reference[t]
        assert last_crossing(x, h, 0.1) == pytest.approx(x_front, abs=1.5 * dx)
        # The initial jump is smeared over a few cells: tolerance proportional to dx (m).
        assert np.interp(0.0, x, h) == pytest.approx(h_0, rel=0.15 * dx)
        assert np.interp(0.0, x, u) == pytest.approx(u_0, rel=0.15 * dx)
        # the reservoir slides rigidly at m t (sampled behind the rarefaction head)
        assert np.interp(-C0 * t + 0.5 * M * t**2 - 1.0, x, u) == pytest.approx(u_res, rel=1e-3)


def test_mangeney_error_shrinks_with_refinement():
    t = 1.0
    errors = []
    for dx in (0.2, 0.1, 0.05):
        (_, x, h, _), = mangeney_run(dx, [t])
        window = x > -10.0  # away from the far end of the finite reservoir
        errors.append(np.sum(np.abs(h - mangeney_depth(x, t))[window]) * dx)
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] < 0.05
    assert np.all(rates > 0.85), rates
