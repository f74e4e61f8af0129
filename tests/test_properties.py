"""Random releases on random smooth terrains: mass is conserved, h >= 0, nothing is NaN.

Hypothesis draws a terrain (a plane, a few Gaussian hills and hollows and a
sine wave), a release (a few paraboloid caps), a rheology and friction
angles, on a small grid closed at its edges, and runs a few steps.

No run may stop with a :class:`NumericalInstabilityError`: these are small
releases on smooth terrain, which the solver must carry through (how a
genuine runaway is stopped is tested in ``test_robustness.py``). Two cases
hypothesis found are kept:

* ``test_a_pile_on_flat_ground_does_not_stop_as_unstable``: on flat ground
  a front node a little thicker than the film flashes to 20 m/s within one
  step; the runaway limit must leave such a run alone.
* ``test_a_long_step_from_rest_conserves_mass``: one node on a steep
  plane and one long call; before the solver bounded its step by the bed's
  acceleration, gravity took the material beyond the wave speeds the step
  was chosen from, the second SSP-RK2 stage overshot and clipping its
  negative thicknesses created mass.
"""

import math

import numpy as np
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st
from landlab import RasterModelGrid

from landlab_granularflow import ShallowGranularFlow
from tests.helpers import closure

SHAPE = (12, 16)
SPACING = 5.0
WIDTH, HEIGHT = (SHAPE[1] - 1) * SPACING, (SHAPE[0] - 1) * SPACING
#: Relative error allowed on the volume: round-off.
VOLUME_RTOL = 1e-12
#: Longest step of the driver, s.
LONGEST_STEP = 2.0


def between(low, high):
    return st.floats(low, high, allow_nan=False, allow_infinity=False)


#: A Gaussian: amplitude (m, a hill or a hollow), centre (m) and width (m).
gaussians = st.tuples(between(-8.0, 8.0), between(0.0, WIDTH), between(0.0, HEIGHT),
                      between(10.0, 30.0))  # fmt: skip
#: A sine wave: amplitude (m), wavelength (m), direction (rad) and phase (rad).
waves = st.tuples(between(0.0, 2.0), between(30.0, 120.0), between(0.0, math.pi),
                  between(0.0, 2.0 * math.pi))  # fmt: skip
#: A paraboloid cap: thickness at the centre (m), centre (m) and radius (m).
caps = st.tuples(between(0.05, 3.0), between(2 * SPACING, WIDTH - 2 * SPACING),
                 between(2 * SPACING, HEIGHT - 2 * SPACING), between(4.0, 20.0))  # fmt: skip


@st.composite
def terrains(draw):
    """Elevation (m) at the nodes of a :data:`SHAPE` grid, smooth on the scale of a cell."""
    x, y = np.meshgrid(np.arange(SHAPE[1]) * SPACING, np.arange(SHAPE[0]) * SPACING)
    slope_x, slope_y = draw(between(-0.6, 0.6)), draw(between(-0.6, 0.6))
    z = slope_x * x + slope_y * y
    for amplitude, x0, y0, width in draw(st.lists(gaussians, max_size=3)):
        z += amplitude * np.exp(-((x - x0) ** 2 + (y - y0) ** 2) / (2.0 * width**2))
    amplitude, wavelength, direction, phase = draw(waves)
    along = x * math.cos(direction) + y * math.sin(direction)
    return (z + amplitude * np.sin(2.0 * math.pi * along / wavelength + phase)).ravel()


@st.composite
def releases(draw):
    """Thickness (m) at the nodes: the sum of one to three paraboloid caps."""
    x, y = np.meshgrid(np.arange(SHAPE[1]) * SPACING, np.arange(SHAPE[0]) * SPACING)
    thickness = np.zeros(SHAPE)
    for top, x0, y0, radius in draw(st.lists(caps, min_size=1, max_size=3)):
        thickness += top * np.maximum(1.0 - ((x - x0) ** 2 + (y - y0) ** 2) / radius**2, 0.0)
    return thickness.ravel()


@st.composite
def models(draw):
    """Keywords of the component: a rheology and friction angles delta <= phi."""
    internal = draw(between(20.0, 40.0))
    rheology = draw(st.sampled_from(["hydraulic", "savage_hutter", "hungr", "mu_i"]))
    return {
        **closure(rheology, internal),
        "basal_friction_angle": internal * draw(between(0.2, 1.0)),
    }


def closed_grid(elevation, thickness):
    grid = RasterModelGrid(SHAPE, xy_spacing=SPACING)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid.add_field("topographic__elevation", elevation, at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    depth[grid.core_nodes] = thickness[grid.core_nodes]
    return grid


def assert_sound(grid, flow):
    """h >= 0; every field finite but arrival_time, NaN only where the flow never came."""
    assert np.all(grid.at_node["granular_flow__depth"] >= 0.0)
    for name, values in grid.at_node.items():
        if name == "granular_flow__arrival_time":
            reached = values[~np.isnan(values)]
            assert np.all((reached >= 0.0) & (reached <= flow.elapsed_time)), name
        else:
            assert np.all(np.isfinite(values)), name


def assert_conserves_mass(flow, released):
    assert abs(flow.total_volume - released) <= VOLUME_RTOL * released
    assert flow.volume_outflow == 0.0


@settings(max_examples=25, deadline=None)
@given(terrains(), releases(), models(),
       st.lists(between(0.01, LONGEST_STEP), min_size=1, max_size=8))  # fmt: skip
def test_random_releases_conserve_mass_and_stay_sound(elevation, thickness, model, steps):
    grid = closed_grid(elevation, thickness)
    flow = ShallowGranularFlow(grid, **model)
    released = flow.total_volume
    assert released > 0.0
    for dt in steps:
        flow.run_one_step(dt)
        assert_sound(grid, flow)
        assert_conserves_mass(flow, released)


#: The pile hypothesis found (m, by row and column), on flat ground by the west wall.
FLAT_PILE = {
    5: {1: 0.334, 2: 0.852, 3: 0.630},
    6: {1: 1.259, 2: 1.777, 3: 1.555, 4: 0.593},
    7: {1: 1.444, 2: 1.962, 3: 1.740, 4: 0.778},
    8: {1: 0.889, 2: 1.407, 3: 1.185, 4: 0.223},
    9: {2: 0.112},
}


def test_a_pile_on_flat_ground_does_not_stop_as_unstable():
    thickness = np.zeros(SHAPE)
    for row, columns in FLAT_PILE.items():
        for column, value in columns.items():
            thickness[row, column] = value
    grid = closed_grid(np.zeros(thickness.size), thickness.ravel())
    flow = ShallowGranularFlow(grid, rheology="hydraulic", basal_friction_angle=20.0)
    released = flow.total_volume
    for _ in range(2):
        flow.run_one_step(0.0625)
        assert_sound(grid, flow)
        assert_conserves_mass(flow, released)


def test_a_long_step_from_rest_conserves_mass():
    # What hypothesis found: one node of 0.125 m on a 26.6 degree plane, one 1 s step.
    x, y = np.meshgrid(np.arange(SHAPE[1]) * SPACING, np.arange(SHAPE[0]) * SPACING)
    thickness = np.zeros(SHAPE)
    thickness[2, 2] = 0.125
    grid = closed_grid(0.5 * y.ravel(), thickness.ravel())
    flow = ShallowGranularFlow(grid, rheology="hydraulic", basal_friction_angle=10.0)
    released = flow.total_volume
    flow.run_one_step(1.0)
    assert_sound(grid, flow)
    assert_conserves_mass(flow, released)
