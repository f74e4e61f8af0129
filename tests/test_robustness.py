"""Faults lose nothing: clear errors, instabilities stopped where they start, restarts exact."""

import warnings

import numpy as np
import pytest
from landlab import NodeStatus
from landlab import RasterModelGrid

from landlab_granularflow import NumericalInstabilityError
from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.io.checkpoint import read_checkpoint
from landlab_granularflow.io.checkpoint import write_checkpoint

from .helpers import periodic_channel

FIELDS = (
    "granular_flow__depth",
    "granular_flow__x_velocity",
    "granular_flow__y_velocity",
    "granular_flow__max_depth",
    "granular_flow__max_speed",
    "granular_flow__max_pressure",
    "granular_flow__max_momentum_flux",
    "granular_flow__arrival_time",
)


def slope(shape=(30, 50)):
    grid = RasterModelGrid(shape, xy_spacing=2.0)
    x, y = grid.x_of_node, grid.y_of_node
    grid.add_field("topographic__elevation", -0.7 * x + 0.01 * (y - 30.0) ** 2, at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    depth[(np.hypot(x - 20.0, y - 30.0) < 8.0) & (grid.status_at_node == 0)] = 1.0
    return grid


@pytest.mark.parametrize("rheology", ["savage_hutter", "hungr"])
def test_a_resumed_run_equals_an_uninterrupted_one(tmp_path, rheology):
    straight = slope()
    flow = ShallowGranularFlow(straight, rheology=rheology)
    for _ in range(6):
        flow.run_one_step(1.0)

    first = slope()
    interrupted = ShallowGranularFlow(first, rheology=rheology)
    for _ in range(3):
        interrupted.run_one_step(1.0)
    write_checkpoint(interrupted, tmp_path / "checkpoint.nc")
    del interrupted, first

    resumed_grid = slope()  # a fresh grid: the release, not the state at 3 s
    resumed = ShallowGranularFlow(resumed_grid, rheology=rheology)
    read_checkpoint(resumed, tmp_path / "checkpoint.nc")
    assert resumed.elapsed_time == 3.0
    for _ in range(3):
        resumed.run_one_step(1.0)
    for name in FIELDS:
        np.testing.assert_array_equal(resumed_grid.at_node[name], straight.at_node[name], name)
    assert (resumed.substeps, resumed.volume_outflow) == (flow.substeps, flow.volume_outflow)


def test_checkpoints_of_other_grids_are_refused(tmp_path):
    grid = slope()
    flow = ShallowGranularFlow(grid)
    flow.run_one_step(0.5)
    write_checkpoint(flow, tmp_path / "c.nc")
    assert not (tmp_path / "c.nc.partial").exists()
    with pytest.raises(ValueError, match="grid"):
        read_checkpoint(ShallowGranularFlow(slope((30, 51))), tmp_path / "c.nc")
    other = slope()
    other.at_node["topographic__elevation"][100] += 1.0
    with pytest.raises(ValueError, match="another DEM"):
        read_checkpoint(ShallowGranularFlow(other), tmp_path / "c.nc")


def test_a_checkpoint_brings_no_material_onto_boundaries(tmp_path):
    # Written on a channel whose ends are looped (their nodes show copies of
    # the cells they stand for), read on one whose ends are walls.
    looped = periodic_channel(30, 1.0)
    looped.at_node["granular_flow__depth"][looped.core_nodes[:12]] = 0.5
    flow = ShallowGranularFlow(looped, rheology="hydraulic", basal_friction_angle=5.0)
    flow.run_one_step(2.0)
    ends = looped.status_at_node == NodeStatus.LOOPED
    assert np.any(looped.at_node["granular_flow__depth"][ends] > 0.0)
    write_checkpoint(flow, tmp_path / "c.nc")
    walled = periodic_channel(30, 1.0)
    walled.set_closed_boundaries_at_grid_edges(True, True, True, True)
    again = ShallowGranularFlow(walled, rheology="hydraulic", basal_friction_angle=5.0)
    read_checkpoint(again, tmp_path / "c.nc")
    assert np.all(walled.at_node["granular_flow__depth"][ends] == 0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "boundary node(s) hold material"
        again.run_one_step(0.5)


def test_a_runaway_is_stopped_with_where_and_what():
    grid = slope()
    flow = ShallowGranularFlow(grid)
    flow.run_one_step(1.0)
    node = int(np.argmax(grid.at_node["granular_flow__depth"]))
    grid.at_node["granular_flow__x_velocity"][node] = 5.0e4  # a driver's mistake
    before = {name: grid.at_node[name].copy() for name in FIELDS}
    with pytest.raises(NumericalInstabilityError, match=rf"node {node} .*x = ") as caught:
        flow.run_one_step(1.0)
    assert caught.value.node == node and caught.value.time == 1.0
    assert "above the limit" in str(caught.value)
    # No step was taken with the runaway state and nothing half-updated was
    # written (the hazard maps did take in the state the driver set).
    for name in FIELDS[:4]:
        np.testing.assert_array_equal(grid.at_node[name], before[name], name)
    grid.at_node["granular_flow__x_velocity"][node] = 0.0
    flow.run_one_step(1.0)  # the run goes on from the fields
    assert flow.elapsed_time == 2.0


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("granular_flow__depth", np.nan, "granular_flow__depth must be finite and >= 0 m"),
        ("granular_flow__depth", np.inf, "granular_flow__depth must be finite and >= 0 m"),
        ("granular_flow__depth", -0.1, "1 node.* node 77"),
        ("granular_flow__x_velocity", np.nan, "granular_flow__x_velocity must be finite"),
        ("topographic__elevation", np.nan, "read_dem fills or closes NoData nodes"),
    ],
)
def test_bad_fields_name_the_node(field, value, message):
    grid = slope()
    flow = ShallowGranularFlow(grid)
    grid.at_node[field][77] = value
    with pytest.raises(ValueError, match=message):
        flow.run_one_step(1.0)
