"""Invariants and well-balancing: mass, symmetry, positivity, lake at rest."""

import numpy as np
import pytest
from landlab import RasterModelGrid

from landlab_granularflow import ShallowGranularFlow
from tests.helpers import centre_line
from tests.helpers import centre_of_mass
from tests.helpers import periodic_channel
from tests.helpers import set_core


def bumpy_box(closed=True, n=41):
    grid = RasterModelGrid((n, n), xy_spacing=0.5, xy_of_lower_left=(-10.0, -10.0))
    if closed:
        grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    x, y = grid.x_of_node, grid.y_of_node
    grid.add_field(
        "topographic__elevation",
        0.3 * x**2 / 20 + 0.5 * np.cos(0.4 * x) * np.cos(0.3 * y) - 0.2 * x,
        at="node",
    )
    grid.add_zeros("granular_flow__depth", at="node")
    set_core(grid, lambda x, y: 1.0 - ((x + 3.0) ** 2 + y**2) / 9.0)
    return grid


@pytest.mark.parametrize("rheology", ["hydraulic", "savage_hutter"])
def test_mass_conserved_to_round_off_in_closed_box(rheology):
    grid = bumpy_box()
    flow = ShallowGranularFlow(grid, rheology=rheology, basal_friction_angle=10.0)
    volume = flow.total_volume
    for _ in range(5):
        flow.run_one_step(0.5)
        h = grid.at_node["granular_flow__depth"]
        assert np.all(np.isfinite(h)) and h.min() >= 0.0
        assert np.all(np.isfinite(grid.at_node["granular_flow__x_velocity"]))
    assert abs(flow.total_volume - volume) / volume < 1e-13
    assert flow.volume_outflow == 0.0


def test_open_boundaries_account_for_outflow():
    grid = bumpy_box(closed=False)
    flow = ShallowGranularFlow(grid, rheology="hydraulic", basal_friction_angle=5.0)
    volume = flow.total_volume
    flow.run_one_step(6.0)
    assert flow.volume_outflow > 0.1 * volume
    assert flow.total_volume + flow.volume_outflow == pytest.approx(volume, rel=1e-12)


def test_mirror_symmetry():
    """A release and terrain symmetric in y give a flow symmetric in y, to round-off.

    Mirrored cells take the same decisions of the rest test too (see
    ``solver._kernels._axis_drive``, which weighs a cell's two faces alike),
    so after 3 s the depths agree to 1e-16 m and the velocities to 3e-15 m/s
    (measured).
    """
    grid = bumpy_box()
    flow = ShallowGranularFlow(grid, rheology="savage_hutter", basal_friction_angle=10.0)
    flow.run_one_step(3.0)
    h = grid.at_node["granular_flow__depth"].reshape(grid.shape)
    v = grid.at_node["granular_flow__y_velocity"].reshape(grid.shape)
    assert h.max() > 0.1
    np.testing.assert_allclose(h, h[::-1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(v, -v[::-1], rtol=0, atol=1e-12)
    assert abs(centre_of_mass(grid)[1]) < 1e-10


def test_runout_independent_of_slope_axis():
    """A release on a plane gives the same result with the slope along x or y."""
    results = []
    for axis in ("x", "y"):
        grid = RasterModelGrid((31, 61) if axis == "x" else (61, 31), xy_spacing=0.5)
        coordinate = grid.x_of_node if axis == "x" else grid.y_of_node
        grid.add_field("topographic__elevation", -0.6 * coordinate, at="node")
        grid.add_zeros("granular_flow__depth", at="node")
        set_core(grid, lambda x, y: 1.0 - (np.hypot(x - 7.5, y - 7.5) / 3.0) ** 2)
        flow = ShallowGranularFlow(grid, rheology="savage_hutter", basal_friction_angle=25.0)
        flow.run_one_step(4.0)
        depth = grid.at_node["granular_flow__depth"].reshape(grid.shape)
        results.append(depth if axis == "x" else depth.T)
        results.append(flow.volume_outflow)
    np.testing.assert_allclose(results[0], results[2], rtol=0, atol=1e-12)
    assert results[1] == pytest.approx(results[3], rel=1e-12, abs=1e-12)


def test_lake_at_rest_over_bumps_is_preserved():
    """K = 1, no friction, hydrostatic reconstruction: b + h = const stays at rest."""
    grid = RasterModelGrid((41, 41), xy_spacing=0.25)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    x, y = grid.x_of_node, grid.y_of_node
    bed = 0.4 * np.exp(-((x - 5.0) ** 2 + (y - 5.0) ** 2) / 4.0) + 0.1 * np.sin(x) * np.cos(2 * y)
    grid.add_field("topographic__elevation", bed, at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    depth[grid.core_nodes] = np.maximum(0.45 - bed[grid.core_nodes], 0.0)  # dry islands too
    flow = ShallowGranularFlow(
        grid,
        rheology="hydraulic",
        basal_friction_angle=0.0,
        reference_slope=0.0,
        options={"hydrostatic_reconstruction": True},
    )
    initial = depth.copy()
    flow.run_one_step(5.0)
    assert flow.substeps > 100
    np.testing.assert_allclose(depth, initial, rtol=0, atol=1e-12)
    speed = np.hypot(
        grid.at_node["granular_flow__x_velocity"], grid.at_node["granular_flow__y_velocity"]
    )
    assert speed.max() < 1e-10


def test_lake_without_reconstruction_is_not_at_rest():
    """The same lake with the centred bed source moves: the test above can fail."""
    grid = RasterModelGrid((41, 41), xy_spacing=0.25)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    x, y = grid.x_of_node, grid.y_of_node
    bed = 0.4 * np.exp(-((x - 5.0) ** 2 + (y - 5.0) ** 2) / 4.0)
    grid.add_field("topographic__elevation", bed, at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    depth[grid.core_nodes] = 0.45 - bed[grid.core_nodes]
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction_angle=0.0, reference_slope=0.0
    )
    flow.run_one_step(1.0)
    speed = np.hypot(
        grid.at_node["granular_flow__x_velocity"], grid.at_node["granular_flow__y_velocity"]
    )
    assert speed.max() > 1e-4


def test_open_boundaries_never_import_material():
    """A mass sliding away from an open edge: the outflow never goes negative."""
    from tests.helpers import channel

    grid = channel(0.0, 20.0, 0.1)
    set_core(grid, lambda x, y: np.where(x < 5.0, 0.5, 0.0))
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction_angle=10.0, reference_slope=30.0
    )
    volume = flow.total_volume
    outflow = [0.0]
    for _ in range(8):
        flow.run_one_step(0.5)
        outflow.append(flow.volume_outflow)
    assert np.all(np.diff(outflow) >= 0.0)
    assert outflow[-1] > 0.1 * volume  # it leaves through the far edge
    assert flow.total_volume + flow.volume_outflow == pytest.approx(volume, rel=1e-12)


def test_uniform_layer_on_a_periodic_incline_stays_uniform():
    # Onset of sliding on an endless incline: no ends, so the layer stays uniform
    # and accelerates at g (sin 30 - cos 30 tan 20) = 1.81281 m/s^2.
    grid = periodic_channel(40, 0.5)
    grid.at_node["granular_flow__depth"][grid.core_nodes] = 0.4
    flow = ShallowGranularFlow(
        grid, rheology="savage_hutter", basal_friction_angle=20.0, reference_slope=30.0
    )
    volume = flow.total_volume
    flow.run_one_step(2.0)
    core = grid.core_nodes
    u = grid.at_node["granular_flow__x_velocity"][core]
    np.testing.assert_allclose(u, 2.0 * 1.81281, rtol=1e-5)
    np.testing.assert_allclose(grid.at_node["granular_flow__depth"][core], 0.4, rtol=1e-12)
    assert flow.total_volume == pytest.approx(volume, rel=1e-13)


def test_material_crosses_the_seam_of_a_periodic_channel():
    grid = periodic_channel(60, 0.5)
    set_core(grid, lambda x, y: 0.5 * (1.0 - ((x - 25.0) / 3.0) ** 2))
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction_angle=25.0, reference_slope=35.0
    )
    volume = flow.total_volume
    for _ in range(8):
        flow.run_one_step(0.5)
    _, h = centre_line(grid)
    assert flow.total_volume == pytest.approx(volume, rel=1e-12)
    assert flow.volume_outflow == 0.0
    # The slide has wrapped round: material is on both sides of the seam.
    assert h[1] > 0.01 and h[-2] > 0.01
