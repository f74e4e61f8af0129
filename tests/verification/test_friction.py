"""The sliding centre of mass and static piles (projection friction and lock).

References: the sliding mass (x_c = x_c0 + 1/2 g (sin(theta) - mu
cos(theta)) t^2 for any K) and static piles (AvaFrame's flat-plane test analogue; the
static-face lock).
"""

import numpy as np
import pytest
from landlab import RasterModelGrid

from landlab_granularflow import ShallowGranularFlow
from tests.helpers import G
from tests.helpers import centre_of_mass
from tests.helpers import channel
from tests.helpers import closure
from tests.helpers import set_core


@pytest.mark.parametrize("rheology", ["hydraulic", "savage_hutter"])
def test_centre_of_mass_acceleration(rheology):
    """theta = 30, mu = tan 20: acceleration 1.81281 m/s^2, x(2 s) - x(0) = 3.6256 m.

    The cap is thin enough (tan(theta) - mu > 2 K H0 / L0) that its rear
    never moves up-slope, the condition under which that law is exact.
    """
    grid = RasterModelGrid((41, 141), xy_spacing=0.25, xy_of_lower_left=(-10.0, -5.0))
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid.add_zeros("topographic__elevation", at="node")
    grid.add_zeros("granular_flow__depth", at="node")
    set_core(grid, lambda x, y: 0.1 * (1.0 - (x**2 + y**2) / 3.0**2))
    flow = ShallowGranularFlow(
        grid,
        **closure(rheology, 30.0),
        basal_friction_angle=20.0,
        reference_slope=30.0,
    )
    x0, y0 = centre_of_mass(grid)
    flow.run_one_step(2.0)
    x1, y1 = centre_of_mass(grid)
    theta, delta = np.radians(30.0), np.radians(20.0)
    acceleration = G * (np.sin(theta) - np.cos(theta) * np.tan(delta))
    assert acceleration == pytest.approx(1.81281, rel=1e-5)
    assert x1 - x0 == pytest.approx(0.5 * acceleration * 2.0**2, rel=5e-3)
    assert y1 == pytest.approx(y0, abs=1e-12)


def run_steps(flow, steps):
    """Advance until at least ``steps`` internal steps were taken, or the
    state is at rest (a fixed point of the step, which is not stepped on)."""
    while flow.substeps < steps and not flow.at_rest:
        flow.run_one_step(20 * flow.calc_time_step())


def flat_heap(rheology, surface_slope, reference_slope):
    """A paraboloid heap of radius 0.9 m whose steepest surface slope is ``surface_slope``.

    (A cone would do for K = 1, but at its apex the limiter steepens the
    discrete gradient of the neighbouring cells by a quarter.)
    """
    grid = RasterModelGrid((41, 41), xy_spacing=0.05, xy_of_lower_left=(-1.0, -1.0))
    grid.add_zeros("topographic__elevation", at="node")
    grid.add_zeros("granular_flow__depth", at="node")
    radius = 0.9
    set_core(grid, lambda x, y: 0.5 * surface_slope * radius * (1.0 - (x**2 + y**2) / radius**2))
    return grid, ShallowGranularFlow(
        grid,
        **closure(rheology, 35.0),
        basal_friction_angle=25.0,
        reference_slope=reference_slope,
    )


@pytest.mark.parametrize(
    "rheology, surface_slope, reference_slope",
    [
        ("hydraulic", 0.3, 0.0),
        ("hydraulic", 0.3, None),
        ("savage_hutter", 0.2, None),
        ("savage_hutter", 0.6, None),  # 0.6 K_act = 0.42 < tan 25 = 0.47
    ],
)
def test_static_heap_stays_exactly_at_rest(rheology, surface_slope, reference_slope):
    """|grad h| K_rest < tan(delta): no motion and no slumping in 1000 steps."""
    grid, flow = flat_heap(rheology, surface_slope, reference_slope)
    initial = grid.at_node["granular_flow__depth"].copy()
    run_steps(flow, 1000)
    assert flow.at_rest and flow.substeps == 1  # at rest after the first step
    # bitwise in the solver's state; the field h = c H may differ in the last bit
    np.testing.assert_allclose(grid.at_node["granular_flow__depth"], initial, rtol=1e-15, atol=0)
    assert np.abs(grid.at_node["granular_flow__x_velocity"]).max() == 0.0
    assert np.abs(grid.at_node["granular_flow__y_velocity"]).max() == 0.0


def test_steep_heap_slumps():
    """A heap steeper than Savage-Hutter's limit at rest cannot rest.

    The least lateral stress a Mohr-Coulomb mass at rest can carry is the
    active one, so on a flat bed it rests while ``K_act |grad h| <= tan(delta)``:
    up to a surface slope of tan 25 / K_act = 0.661 (K_act = 0.705 for phi =
    35, delta = 25). On the grid the steepest difference between nodes at the
    heap's margin is gentler than its surface slope there, and the discrete
    limit lies between 0.68 (rests) and 0.70 (slumps, measured). A heap of
    0.8 slumps; one of 0.6 rests (``test_static_heap_stays_exactly_at_rest``).
    """
    grid, flow = flat_heap("savage_hutter", 0.8, None)
    initial = grid.at_node["granular_flow__depth"].copy()
    flow.run_one_step(0.2)
    assert not flow.at_rest
    assert np.abs(grid.at_node["granular_flow__depth"] - initial).max() > 1e-2


def inclined_layer(slope, reference):
    """A 0.2 m layer with edges of slope 0.05 on a plane, in either mode."""
    grid = channel(0.0, 20.0, 0.05, open_ends=False)
    x = grid.x_of_node
    if not reference:
        grid.at_node["topographic__elevation"][:] = -np.tan(np.radians(slope)) * x
    set_core(grid, lambda x, y: np.minimum(0.2, 0.05 * np.minimum(x - 4.0, 16.0 - x)))
    flow = ShallowGranularFlow(
        grid,
        rheology="hydraulic",
        basal_friction_angle=25.0,
        reference_slope=slope if reference else None,
    )
    return grid, flow


@pytest.mark.parametrize("reference", [True, False])
def test_layer_below_friction_angle_stays_at_rest(reference):
    grid, flow = inclined_layer(20.0, reference)
    initial = grid.at_node["granular_flow__depth"].copy()
    run_steps(flow, 400)
    assert flow.at_rest
    np.testing.assert_allclose(grid.at_node["granular_flow__depth"], initial, rtol=1e-15, atol=0)
    assert np.abs(grid.at_node["granular_flow__x_velocity"]).max() == 0.0


@pytest.mark.parametrize(
    "reference, acceleration",
    [
        # g (sin(theta) - cos(theta) tan(delta)) along the reference plane
        (True, 0.94335),
        # its horizontal projection, times cos(theta) (0.81700)
        (False, 0.81700),
    ],
)
def test_layer_above_friction_angle_accelerates(reference, acceleration):
    grid, flow = inclined_layer(30.0, reference)
    x0 = centre_of_mass(grid)[0]
    flow.run_one_step(0.5)
    x1 = centre_of_mass(grid)[0]
    assert x1 - x0 == pytest.approx(0.5 * acceleration * 0.5**2, rel=1e-3)
