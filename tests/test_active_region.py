"""The active region changes the cost of a step, never its result."""

import numpy as np
import pytest
from landlab import NodeStatus
from landlab import RasterModelGrid

from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.demo import slope_to_flat

from .helpers import closure
from .helpers import periodic_channel

STATE = ("granular_flow__depth", "granular_flow__x_velocity", "granular_flow__y_velocity")
MAPS = (
    "granular_flow__max_depth",
    "granular_flow__max_speed",
    "granular_flow__max_pressure",
    "granular_flow__max_momentum_flux",
    "granular_flow__arrival_time",
)


def slope_case(active_region, rheology="savage_hutter"):
    """A release on a 35 degree slope into a flat, walls on three sides, open at the toe."""
    grid = RasterModelGrid((40, 90), xy_spacing=2.0)
    x, y = grid.x_of_node, grid.y_of_node
    grid.add_field("topographic__elevation", slope_to_flat(x, 35.0, 20.0, 90.0), at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    depth[(np.hypot(x - 30.0, y - 36.0) < 12.0) & (grid.status_at_node == 0)] = 1.5
    grid.set_closed_boundaries_at_grid_edges(True, True, True, False)
    # A friction map: a strip of low friction across the path.
    friction = np.where(np.abs(x - 80.0) < 10.0, 12.0, 22.0)
    flow = ShallowGranularFlow(
        grid,
        **closure(rheology, 30.0),
        basal_friction_angle=friction,
        options={"active_region": active_region},
    )
    return grid, flow


def heap_case(active_region, rheology="hydraulic"):
    """A heap on a bumpy reference plane that slumps and comes to rest (static lock)."""
    grid = RasterModelGrid((50, 50), xy_spacing=0.1)
    x, y = grid.x_of_node, grid.y_of_node
    grid.add_field("topographic__elevation", 0.02 * np.sin(x) * np.cos(y), at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    depth[:] = np.maximum(0.3 - np.hypot(x - 2.0, y - 2.4), 0.0)
    depth[grid.status_at_node != 0] = 0.0
    flow = ShallowGranularFlow(
        grid,
        rheology=rheology,
        basal_friction_angle=25.0,
        reference_slope=10.0,
        options={"hydrostatic_reconstruction": True, "active_region": active_region},
    )
    return grid, flow


@pytest.mark.parametrize(
    "case, rheology, calls",
    [(slope_case, "savage_hutter", 24), (slope_case, "hydraulic", 4), (heap_case, "hydraulic", 6)],
)
def test_results_are_those_of_the_whole_grid(case, rheology, calls):
    runs = [case(active, rheology) for active in (True, False)]
    for _ in range(calls):
        for _, flow in runs:
            flow.run_one_step(0.5)
    (tiled_grid, tiled), (full_grid, full) = runs
    for name in STATE + MAPS:
        np.testing.assert_array_equal(tiled_grid.at_node[name], full_grid.at_node[name], name)
    assert tiled.substeps == full.substeps
    assert tiled.volume_outflow == pytest.approx(full.volume_outflow, rel=1e-12, abs=1e-12)
    if case is slope_case and rheology == "savage_hutter":
        assert full.volume_outflow > 0.0  # the comparison covered the open boundary
    if case is heap_case:
        assert tiled.total_volume == pytest.approx(full.total_volume, rel=1e-13)


def test_region_follows_the_flow_and_holds_all_material():
    grid, flow = slope_case(active_region=True)
    interior = (grid.shape[0] - 2) * (grid.shape[1] - 2)
    flow.run_one_step(0.1)
    solver = flow._link.solver
    assert solver.active_node_count < 0.5 * interior  # the release and its halo
    sizes = []
    for _ in range(10):
        flow.run_one_step(0.6)
        inside = np.zeros(grid.number_of_nodes, dtype=bool)
        for start, stop in solver.segments:
            inside[start:stop] = True
        assert np.all(solver.thickness[~inside] == 0.0)
        sizes.append(solver.active_node_count)
    assert max(sizes) > sizes[0]  # it grew with the flow


def test_driver_edits_anywhere_are_picked_up():
    runs = [slope_case(active) for active in (True, False)]
    for grid, flow in runs:
        flow.run_one_step(1.0)
        # Far from the flow: new material, and a velocity on a dry node.
        far = grid.find_nearest_node((150.0, 60.0))
        grid.at_node["granular_flow__depth"][far] = 0.8
        grid.at_node["granular_flow__x_velocity"][far + 3] = 5.0
        before = flow.total_volume
        flow.run_one_step(1.0)
        assert flow.total_volume == pytest.approx(before, rel=1e-12)
        assert grid.at_node["granular_flow__x_velocity"][far + 3] == 0.0  # dry: no speed
        assert grid.at_node["granular_flow__max_depth"][far] == pytest.approx(0.8)  # flat ground
        flow.run_one_step(1.0)
    (tiled_grid, _), (full_grid, _) = runs
    for name in STATE + MAPS:
        np.testing.assert_array_equal(tiled_grid.at_node[name], full_grid.at_node[name], name)


@pytest.mark.parametrize("looped", [False, True])
def test_fields_as_written_are_not_read_again(looped):
    # On a looped raster material crosses the seam and the looped nodes
    # show copies of it: the fields still hold what was written, and only a
    # driver's edit makes the component read them again.
    grid = periodic_channel(40, 1.0)
    if not looped:
        grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    depth = grid.at_node["granular_flow__depth"]
    depth[grid.core_nodes[grid.x_of_node[grid.core_nodes] > 30.0]] = 0.5
    grid.at_node["granular_flow__x_velocity"] = np.where(depth > 0.0, 2.0, 0.0)
    flow = ShallowGranularFlow(grid, rheology="hydraulic", basal_friction_angle=5.0)
    flow.run_one_step(1.0)
    solver = flow._link.solver
    loads = []
    set_state = solver.set_state
    solver.set_state = lambda *state: (loads.append(flow.elapsed_time), set_state(*state))
    for _ in range(3):
        flow.run_one_step(0.5)
    if looped:
        assert np.any(depth[grid.status_at_node == NodeStatus.LOOPED] > 0.0)
    assert loads == []
    depth[grid.core_nodes[5]] += 0.1  # an edit
    flow.run_one_step(0.5)
    assert loads == [2.5]
