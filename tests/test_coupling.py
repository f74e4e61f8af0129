"""ShallowGranularFlow in a Landlab model: a landslide dams a valley; an entraining one.

The runout shares the grid with Landlab's flow routing. After the slide the
deposit is added to the topography, and ``FlowAccumulator`` with its
depression handler finds the lake that the landslide dam impounds upstream.
A slide that ``LandslideProbability`` releases entrains soil as it runs,
``deposit()`` lays it down, and flow routing and ``LinearDiffuser`` run on
the changed surface.
"""

import numpy as np
import pytest
from landlab import RasterModelGrid
from landlab.components import FlowAccumulator
from landlab.components import LandslideProbability
from landlab.components import LinearDiffuser

from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.release import release_from_landslide_probability
from tests.test_release import landslide_grid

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


def test_an_entraining_landslide_changes_the_landscape_that_other_components_see():
    # LandslideProbability picks the failing soil, the flow entrains more as
    # it runs out, deposit() lays it all down, and Landlab's flow routing and
    # hillslope diffusion run on the new surface. Walls all round: the mass of
    # bed and flow (the bed at the soil's 1800 kg/m3, the flow at 2000) stays.
    grid = landslide_grid()
    LandslideProbability(grid, number_of_iterations=50, seed=7).calculate_landslide_probability()
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    release_from_landslide_probability(grid, threshold=0.5)
    failed = grid.at_node["granular_flow__depth"] > 0.0
    soil = grid.add_field("soil__depth", np.where(failed, 0.0, grid.at_node["soil__thickness"]))
    core = grid.status_at_node == grid.BC_NODE_IS_CORE
    z = grid.at_node["topographic__elevation"]
    flow = ShallowGranularFlow(
        grid, basal_friction_angle=15.0, entrainment="hungr", growth_rate=0.05,
        bed_density=1800.0,
    )  # fmt: skip

    def mass():
        """kg: the bed above the datum and the flow."""
        bed = 1800.0 * float(np.sum(z[core])) * grid.dx * grid.dy
        return bed + 2000.0 * flow.total_volume

    before = mass()
    released = flow.total_volume
    for _ in range(20):
        flow.run_one_step(1.0)
    assert flow.entrained_volume > 0.1 * released
    assert flow.total_volume == pytest.approx(released + flow.entrained_volume, rel=1e-12)
    assert np.all(soil >= 0.0)
    assert mass() == pytest.approx(before, rel=1e-12)

    laid = flow.deposit()
    assert laid == pytest.approx((released + flow.entrained_volume) * 2000.0 / 1800.0, rel=1e-12)
    assert flow.total_volume == 0.0
    assert mass() == pytest.approx(before, rel=1e-12)

    routing = FlowAccumulator(grid, flow_director="D8")
    routing.run_one_step()
    # Every core cell drains to a pit of the walled grid: the pits' areas add up to the grid's.
    pits = core & (grid.at_node["flow__receiver_node"] == np.arange(grid.number_of_nodes))
    area = grid.at_node["drainage_area"]
    assert np.sum(area[pits]) == pytest.approx(np.count_nonzero(core) * grid.dx * grid.dy)
    surface = z.copy()
    LinearDiffuser(grid, linear_diffusivity=0.05).run_one_step(50.0)
    assert np.abs(z - surface).max() > 1e-3  # the diffuser moved the deposit's edges
    assert mass() == pytest.approx(before, rel=1e-12)
