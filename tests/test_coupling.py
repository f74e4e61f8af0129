"""ShallowGranularFlow in a Landlab model: a landslide dams a valley.

The runout shares the grid with Landlab's flow routing. After the slide the
deposit is added to the topography, and ``FlowAccumulator`` with its
depression handler finds the lake that the landslide dam impounds upstream.
"""

import numpy as np
import pytest
from landlab import RasterModelGrid
from landlab.components import FlowAccumulator

from landlab_granularflow import ShallowGranularFlow

SPACING = 5.0
VALLEY_AXIS = 0.5 * 49 * SPACING


def valley():
    """A V-shaped valley (31 degree flanks) falling 3 % to an outlet at x = 0."""
    grid = RasterModelGrid((50, 100), xy_spacing=SPACING)
    x, y = grid.x_of_node, grid.y_of_node
    grid.add_field(
        "topographic__elevation", 0.03 * x + 0.6 * np.abs(y - VALLEY_AXIS), at="node"
    )
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    outlet = grid.find_nearest_node((0.0, VALLEY_AXIS))
    grid.status_at_node[outlet] = grid.BC_NODE_IS_FIXED_VALUE
    depth = grid.add_zeros("granular_flow__depth", at="node")
    # A 60 m x 40 m slab, 4 m thick, on the north flank 70 m above the axis.
    release = (np.abs(x - 250.0) < 30.0) & (np.abs(y - VALLEY_AXIS - 70.0) < 20.0)
    depth[release & (grid.status_at_node == grid.BC_NODE_IS_CORE)] = 4.0
    return grid, outlet


def lake_nodes(grid):
    return grid.at_node["flood_status_code"] == 3  # DepressionFinderAndRouter: flooded


def test_landslide_dam_impounds_a_lake():
    grid, outlet = valley()
    routing = FlowAccumulator(
        grid, flow_director="D8", depression_finder="DepressionFinderAndRouter"
    )
    routing.run_one_step()
    catchment = grid.at_node["drainage_area"][outlet]
    assert not np.any(lake_nodes(grid))  # the valley drains freely

    flow = ShallowGranularFlow(grid, basal_friction_angle=22.0)
    released = flow.total_volume
    for _ in range(60):  # a model loop: the runout, 1 s at a time
        flow.run_one_step(1.0)
    deposit = flow.vertical_thickness
    assert np.sum(deposit) * SPACING**2 == pytest.approx(released, rel=1e-12)
    x, y = grid.x_of_node, grid.y_of_node
    crest = np.argmax(deposit)
    assert abs(y[crest] - VALLEY_AXIS) < 2 * SPACING  # the slide reached the valley floor

    grid.at_node["topographic__elevation"][:] += deposit
    routing.run_one_step()
    lake = lake_nodes(grid)
    assert np.count_nonzero(lake) >= 20
    # The lake lies on the valley floor upstream of the dam, at most as deep
    # as the dam is high, and the outlet still drains the whole catchment; a
    # pond may fill a hollow of the hummocky deposit itself (one node of 106
    # downstream of the crest, three on its flanks, measured).
    assert np.count_nonzero(x[lake] < x[crest] - SPACING) <= 0.05 * np.count_nonzero(lake)
    impounded = lake & (deposit == 0.0)
    assert np.count_nonzero(impounded) >= 20
    assert np.all(np.abs(y[impounded] - VALLEY_AXIS) <= 2 * SPACING)
    assert 0.5 < grid.at_node["depression__depth"].max() <= deposit.max()
    assert grid.at_node["drainage_area"][outlet] == pytest.approx(catchment, rel=1e-12)
