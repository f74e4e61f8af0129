"""A loop's promise to leave the fields alone changes the cost of a call, never its result.

Under ``options={"driver_edits": "none"}`` a call compares only the flow's
region and one slab of the rest of the grid with what the solver holds
(see :mod:`landlab_granularflow.solver_link`); a change it finds is refused
by name, and ``fields_changed()`` lets a loop make one.
"""

import math

import numpy as np
import pytest
from landlab import RasterModelGrid

from landlab_granularflow import FieldEditError
from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.fields import PEAK_FIELDS
from landlab_granularflow.solver_link import SLAB_NODES
from landlab_granularflow.solver_link import STATE_FIELDS


def v_valley(driver_edits, shape=(50, 110), **keywords):
    """A walled V-valley (flanks of 31 degrees, floor falling at 17) with a pile high up."""
    grid = RasterModelGrid(shape, xy_spacing=1.0)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    x, y = grid.x_of_node, grid.y_of_node
    centre = 0.5 * (shape[0] - 1)
    z = 0.6 * np.abs(y - centre) + 0.3 * (110.0 - x)
    grid.add_field("topographic__elevation", z, at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    depth[(np.hypot(x - 15.0, y - centre - 4.0) < 5.0) & (grid.status_at_node == 0)] = 2.0
    if "entrainment" in keywords:
        grid.add_full("soil__depth", 0.5, at="node")
    flow = ShallowGranularFlow(
        grid, basal_friction_angle=20.0, internal_friction_angle=30.0,
        options={"driver_edits": driver_edits}, **keywords,
    )  # fmt: skip
    return grid, flow


def one_step_calls(flow, count):
    for _ in range(count):
        flow.run_one_step(flow.calc_time_step())


@pytest.mark.parametrize("entrainment", [None, "hungr"])
def test_the_promise_changes_no_result(entrainment):
    erosion = {} if entrainment is None else {"entrainment": entrainment, "growth_rate": 0.01}
    runs = [v_valley(edits, **erosion) for edits in ("anywhere", "none")]
    for _, flow in runs:
        one_step_calls(flow, 40)
        flow.run_one_step(2.0)
        one_step_calls(flow, 10)
    (grid, flow), (promised_grid, promised) = runs
    assert flow.substeps == promised.substeps > 50
    names = STATE_FIELDS + PEAK_FIELDS + ("topographic__elevation",)
    for name in names + (("soil__depth",) if entrainment else ()):
        np.testing.assert_array_equal(promised_grid.at_node[name], grid.at_node[name], name)


def test_a_deposit_and_the_next_release_are_taken_up():
    grid, flow = v_valley("none", entrainment="hungr", growth_rate=0.01)
    one_step_calls(flow, 20)
    laid = flow.deposit()  # changes the DEM and the flow's fields through the component
    flow.run_one_step(0.5)
    assert laid > 0.0 and flow.total_volume == 0.0
    depth = grid.at_node["granular_flow__depth"]
    release = grid.core_nodes[:30]
    depth[release] = 1.0  # a driver's release: told, it is taken up
    flow.fields_changed()
    entrained = flow.entrained_volume
    released = np.sum(flow.vertical_thickness)  # m3 on cells of 1 m2
    flow.run_one_step(0.1)
    gained = flow.entrained_volume - entrained
    assert flow.total_volume == pytest.approx(released + gained, rel=1e-12)


@pytest.mark.parametrize(
    "name, where, change",
    [
        ("granular_flow__depth", "far", 1.0),
        ("granular_flow__depth", "in the flow", 0.25),
        ("granular_flow__x_velocity", "in the flow", 3.0),
        ("topographic__elevation", "far", -0.5),
        ("topographic__elevation", "in the flow", 0.5),
    ],
)
def test_an_edit_despite_the_promise_is_refused_by_name(name, where, change):
    grid, flow = v_valley("none", shape=(110, 200))
    one_step_calls(flow, 3)
    if where == "far":
        node = grid.find_nearest_node((180.0, 100.0))
    else:
        node = int(np.argmax(grid.at_node["granular_flow__depth"]))
    solver = flow._link.solver
    near = any(start <= node < stop for start, stop in solver.segments)
    assert near == (where != "far")
    grid.at_node[name][node] += change
    time, state = flow.elapsed_time, [grid.at_node[field].copy() for field in STATE_FIELDS]
    # Every slab holds SLAB_NODES nodes or more: the grid is covered within these calls.
    calls = 1 if near else math.ceil(grid.number_of_nodes / SLAB_NODES) + 1
    with pytest.raises(FieldEditError, match=rf"{name} changed .* at node {node} .*'none'"):
        for _ in range(calls):
            flow.run_one_step(0.01)
            if flow.elapsed_time == time + 0.01:  # before the slab reached it
                time = flow.elapsed_time
                state = [grid.at_node[field].copy() for field in STATE_FIELDS]
    # The refused call changed nothing; told, the next takes the edit up.
    assert flow.elapsed_time == time
    for field, before in zip(STATE_FIELDS, state, strict=True):
        assert np.array_equal(grid.at_node[field], before) or field == name
    flow.fields_changed()
    flow.run_one_step(0.01)
    assert flow.elapsed_time == pytest.approx(time + 0.01, abs=1e-15)


def test_the_option_is_checked():
    with pytest.raises(ValueError, match="driver_edits must be 'anywhere' or 'none'"):
        v_valley("never")


@pytest.mark.parametrize("entrainment", [None, "hungr"])
def test_a_restore_under_the_promise_is_the_components_own_change(entrainment):
    erosion = {} if entrainment is None else {"entrainment": entrainment, "growth_rate": 0.01}
    grid, flow = v_valley("none", **erosion)
    one_step_calls(flow, 10)
    snapshot = flow.snapshot()
    expected = [grid.at_node[name].copy() for name in STATE_FIELDS]
    one_step_calls(flow, 10)
    flow.restore(snapshot)  # writes the fields (and the eroded bed) itself
    for name, values in zip(STATE_FIELDS, expected, strict=True):
        np.testing.assert_array_equal(grid.at_node[name], values, name)
    one_step_calls(flow, 5)
    assert flow.elapsed_time > snapshot["clock"]["elapsed_time"]
