"""Metric-consistent DEM mode (form B, see ``landlab_granularflow/terrain.py``).

On a plane of slope theta a mass must move a horizontal distance equal to
its along-slope distance times cos(theta), in any direction relative to the
grid, and the DEM mode must reproduce the reference-plane solutions once
their coordinates are mapped (x_h = c x_s, H = h / c, u_h = c u_s).
"""

import numpy as np
import pytest
from landlab import RasterModelGrid

from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.demo import slope_to_flat
from tests.helpers import centre_line
from tests.helpers import centre_of_mass
from tests.helpers import channel
from tests.helpers import run_to
from tests.helpers import second_moment_length
from tests.helpers import set_core

THETA = np.radians(35.0)
COS = np.cos(THETA)
#: Horizontal acceleration g (sin(theta) - mu cos(theta)) cos(theta), mu = tan 25 (M1).
A_H = 1.53967


def test_horizontal_acceleration_reference_value():
    a_s = 9.81 * (np.sin(THETA) - np.cos(THETA) * np.tan(np.radians(25.0)))
    assert a_s == pytest.approx(1.87959, rel=1e-5)
    assert a_s * COS == pytest.approx(A_H, rel=1e-5)


def test_planar_slope_point_like_mass_m1():
    """x_c(t) = x0 + a_h t^2 / 2: 3.07934 m at 2 s, 19.24589 m at 5 s."""
    grid = channel(-5.0, 40.0, 0.1)
    grid.at_node["topographic__elevation"][:] = -np.tan(THETA) * grid.x_of_node
    set_core(grid, lambda x, y: 0.05 * (1.0 - (x / 2.0) ** 2))
    flow = ShallowGranularFlow(grid, rheology="savage_hutter", basal_friction_angle=25.0,
                               internal_friction_angle=35.0)
    x0 = centre_of_mass(grid)[0]
    for _, travel in zip(run_to(flow, [2.0, 5.0]), [3.07934, 19.24589], strict=True):
        assert centre_of_mass(grid)[0] - x0 == pytest.approx(travel, rel=1e-3)
        # form A (horizontal read as along-slope) would give travel / cos(theta)
        assert travel / COS > 1.2 * travel


@pytest.mark.parametrize("azimuth", [30.0, 45.0])
def test_oblique_plane_m2(azimuth):
    """Fall line at an angle to the grid: same travel, direction within 0.5 degrees."""
    grid = RasterModelGrid((81, 81), xy_spacing=0.25, xy_of_lower_left=(-5.0, -5.0))
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    direction = np.radians(azimuth)
    fall = grid.x_of_node * np.cos(direction) + grid.y_of_node * np.sin(direction)
    grid.add_field("topographic__elevation", -np.tan(THETA) * fall, at="node")
    grid.add_zeros("granular_flow__depth", at="node")
    set_core(grid, lambda x, y: 0.05 * (1.0 - ((x + 2.0) ** 2 + (y + 2.0) ** 2) / 1.5**2))
    flow = ShallowGranularFlow(grid, rheology="hydraulic", basal_friction_angle=25.0)
    x0, y0 = centre_of_mass(grid)
    flow.run_one_step(2.0)
    x1, y1 = centre_of_mass(grid)
    assert np.hypot(x1 - x0, y1 - y0) == pytest.approx(3.07934, rel=5e-3)
    assert np.degrees(np.arctan2(y1 - y0, x1 - x0)) == pytest.approx(azimuth, abs=0.5)


def cap_on_slope(dem, dx):
    """The parabolic cap, case A: in reference-plane mode, or on the tilted DEM with
    mapped coordinates."""
    grid = channel(-25.0, 100.0, dx)
    if dem:
        grid.at_node["topographic__elevation"][:] = -np.tan(THETA) * grid.x_of_node
        # bed-normal depth h(x_s) with x_s = x_h / c
        set_core(grid, lambda x, y: 1.0 - (x / COS / 20.0) ** 2)
    else:
        set_core(grid, lambda x, y: 1.0 - (x / 20.0) ** 2)
    return grid, ShallowGranularFlow(
        grid,
        rheology="savage_hutter",
        basal_friction_angle=25.0,
        internal_friction_angle=35.0,
        reference_slope=None if dem else 35.0,
    )


def test_dem_mode_matches_reference_plane_m3():
    """M3 at t = 2 and 5 s: L_h = 17.2947 / 21.6353, dx_c = 3.0793 / 19.2459,
    H_max = 1.15643 / 0.92442, and the same solution as the reference plane mapped."""
    ref_grid, ref = cap_on_slope(False, 0.1)
    dem_grid, dem = cap_on_slope(True, 0.1 * COS)
    expected = {2.0: (17.2947, 3.0793, 1.15643), 5.0: (21.6353, 19.2459, 0.92442)}
    for t in sorted(expected):
        ref.run_one_step(t - ref.elapsed_time)
        dem.run_one_step(t - dem.elapsed_time)
        xs, hs = centre_line(ref_grid)
        xh, hh = centre_line(dem_grid)
        vertical = hh / COS
        centre_s = np.sum(hs * xs) / np.sum(hs)
        centre_h = np.sum(vertical * xh) / np.sum(vertical)
        length, travel, height = expected[t]
        # The Savage-Hutter switch (width 1e-3 /s) makes the centres sensitive
        # to round-off: a change of tanh by a few ulp moves either by up to
        # 4e-4 (relative), on top of a discretisation gap of 1.8e-3 between
        # the two forms at this spacing.
        assert centre_h == pytest.approx(travel, rel=2e-3)
        assert centre_h == pytest.approx(COS * centre_s, rel=3e-3)
        assert vertical.max() == pytest.approx(height, rel=0.01)
        # Savage-Hutter tips lengthen the second-moment L (see test_similarity)
        assert second_moment_length(xh, vertical, centre_h) == pytest.approx(length, rel=0.025)
        # the mapped profiles agree point by point
        np.testing.assert_allclose(np.interp(xs * COS, xh, hh), hs, atol=0.02)
        assert dem.total_volume == pytest.approx(np.sum(vertical) * dem_grid.dx**2 * 3, rel=1e-12)


def test_angle_of_reach_v8():
    """Centre of mass of a compact release stops where the energy line says:
    H/L = tan(delta) within 5 % (curvature term off; the continuum's own
    collisional loss gives +2.4 %)."""
    grid = channel(-1.0, 40.0, 0.05)
    z = grid.at_node["topographic__elevation"]
    # 35 degree incline, circular arc of radius 5 m, flat from x = 14 m
    z[:] = slope_to_flat(grid.x_of_node, 35.0, 5.0, 14.0)
    cos = 1.0 / np.sqrt(1.0 + np.tan(THETA) ** 2)
    set_core(grid, lambda x, y: cos * 0.2 * (1.0 - ((x - 1.0) / 1.0) ** 2))
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction_angle=25.0, centripetal_friction=False
    )
    h = grid.at_node["granular_flow__depth"]

    def centre():
        vertical = h / cos if flow.elapsed_time == 0.0 else h / flow_cosine()
        return (np.sum(vertical * grid.x_of_node) / vertical.sum(),
                np.sum(vertical * (z + 0.5 * vertical)) / vertical.sum())

    def flow_cosine():
        slope = np.gradient(z.reshape(grid.shape), grid.dx, axis=1).ravel()
        return 1.0 / np.sqrt(1.0 + slope**2)

    def bulk_moving():
        # Films thinner than the film thickness, left on the incline (steeper
        # than the friction angle), creep on at about 1 mm/s; all else must stop.
        moving = grid.at_node["granular_flow__x_velocity"] != 0.0
        return np.any(h[moving] > flow.film_thickness)

    x0, z0 = centre()
    flow.run_one_step(1.0)
    while flow.elapsed_time < 30.0 and bulk_moving():
        flow.run_one_step(1.0)
    assert not bulk_moving()
    assert flow.elapsed_time < 30.0
    x1, z1 = centre()
    reach = (z0 - z1) / (x1 - x0)
    assert reach / np.tan(np.radians(25.0)) == pytest.approx(1.0, abs=0.05)
    assert flow.total_volume == pytest.approx(np.sum(h / flow_cosine()) * grid.dx**2, rel=1e-9)
