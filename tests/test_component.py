"""ShallowGranularFlow follows Landlab's component conventions."""

import math

import numpy as np
import pytest
from landlab import FieldError
from landlab import HexModelGrid
from landlab import RasterModelGrid
from landlab.components import COMPONENTS

from landlab_granularflow import Coulomb
from landlab_granularflow import Hydraulic
from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.options import NumericalOptions

KEYS = {"dtype", "intent", "optional", "units", "mapping", "doc"}


def make_grid(shape=(6, 7)):
    grid = RasterModelGrid(shape, xy_spacing=2.0)
    grid.add_zeros("topographic__elevation", at="node")
    grid.add_zeros("granular_flow__depth", at="node")
    return grid


def test_info_schema():
    cls = ShallowGranularFlow
    assert cls._name == cls.__name__
    assert cls._unit_agnostic is False
    # No paper describes the component itself yet: no required citation, as its docstring
    # says (Landlab lists _cite_as under "Required Software Citation(s)").
    assert cls._cite_as == "" and "None Listed" in cls.__doc__
    for name, meta in cls._info.items():
        assert set(meta) == KEYS, name
        assert meta["intent"] in {"in", "out", "inout"}
        assert meta["mapping"] == "node"
        np.dtype(meta["dtype"])
        assert "__" in name


def test_field_docs_match_landlab():
    for other in COMPONENTS:
        for name, meta in other._info.items():
            ours = ShallowGranularFlow._info.get(name)
            if ours is not None and ours["mapping"] == meta["mapping"]:
                assert ours["doc"] == meta["doc"], (name, other.__name__)


def test_creates_every_output_field_with_defaults():
    grid = RasterModelGrid((10, 10))
    for name in ShallowGranularFlow.input_var_names:
        grid.add_zeros(name, at="node")
    ShallowGranularFlow(grid)
    for name in ShallowGranularFlow.output_var_names:
        assert grid.at_node[name].dtype == np.float64
    assert np.all(np.isnan(grid.at_node["granular_flow__arrival_time"]))


def test_missing_input_field():
    grid = RasterModelGrid((4, 5))
    grid.add_zeros("topographic__elevation", at="node")
    with pytest.raises(FieldError, match="granular_flow__depth"):
        ShallowGranularFlow(grid)


def test_requires_a_raster_grid():
    grid = HexModelGrid((4, 4))
    grid.add_zeros("topographic__elevation", at="node")
    grid.add_zeros("granular_flow__depth", at="node")
    with pytest.raises(ValueError, match="RasterModelGrid"):
        ShallowGranularFlow(grid)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"rheology": "bingham"}, "unknown rheology 'bingham'"),
        ({"basal_friction": "glue"}, "unknown basal_friction 'glue'"),
        ({"basal_friction_angle": 35.0, "internal_friction_angle": 30.0}, "must not exceed"),
        ({"basal_friction_angle": -1.0}, r"must be an angle in \w+ in \[0, 90"),
        ({"basal_friction_angle": math.nan}, "finite angle"),
        ({"internal_friction_angle": 90.0}, "internal_friction_angle"),
        ({"reference_slope": 95.0}, "reference_slope"),
        ({"density": 0.0}, "density must be a positive number"),
        ({"options": {"cfl": 0.7}}, "cfl must be in"),
        ({"gravity": -9.81}, "gravity"),
        ({"options": {"pressure_form": "weak"}}, "pressure_form"),
        ({"options": {"hydrostatic_reconstruction": True}}, "needs reference_slope"),
        ({"options": {"film_thickness": 0.0}}, "film_thickness"),
        ({"options": {"arrival_depth": -1.0}}, "arrival_depth must be a positive number"),
        ({"options": {"dtype": "float16"}}, "dtype must be 'float64' or 'float32'"),
        ({"options": {"clf": 0.3}}, r"clf: not a numerical option \(did you mean cfl\?\)"),
        ({"options": [("cfl", 0.3)]}, "options must be a NumericalOptions, a dict"),
        ({"cfl": 0.3}, r"cfl: a numerical option, not a keyword; pass it in options"),
        ({"dtype": "float32", "film_thickness": 0.1}, r"dtype, film_thickness: a numerical"),
    ],
)
def test_bad_parameters_raise_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        ShallowGranularFlow(make_grid(), **kwargs)


@pytest.mark.parametrize("dt", [-1.0, math.nan, math.inf])
def test_bad_dt(dt):
    flow = ShallowGranularFlow(make_grid())
    with pytest.raises(ValueError, match="dt must be"):
        flow.run_one_step(dt)


def test_bad_depth():
    grid = make_grid()
    grid.at_node["granular_flow__depth"][8] = -0.1
    flow = ShallowGranularFlow(grid)
    with pytest.raises(ValueError, match="node 8"):
        flow.run_one_step(1.0)


def test_material_on_boundary_nodes_is_reported():
    grid = make_grid()
    grid.at_node["granular_flow__depth"][0] = 1.0
    flow = ShallowGranularFlow(grid)
    with pytest.warns(UserWarning, match="1 boundary node"):
        flow.run_one_step(0.1)
    assert grid.at_node["granular_flow__depth"][0] == 0.0


def test_objects_can_be_passed_and_parameters_are_reported():
    flow = ShallowGranularFlow(
        make_grid(), rheology=Hydraulic(), basal_friction=Coulomb(basal_friction_angle=12.0)
    )
    assert flow.parameters["rheology"] == "hydraulic"
    assert flow.parameters["basal_friction_angle"] == 12.0
    assert flow.basal_friction.coefficient == pytest.approx(math.tan(math.radians(12.0)))


def test_options_as_an_object_or_a_dict_are_the_same_run():
    by_dict = ShallowGranularFlow(make_grid(), options={"cfl": 0.3, "dtype": "float32"})
    by_object = ShallowGranularFlow(make_grid(), options=NumericalOptions(cfl=0.3, dtype="float32"))
    assert by_dict.options == by_object.options == NumericalOptions(cfl=0.3, dtype=np.float32)
    assert (by_dict.parameters["cfl"], by_dict.parameters["dtype"]) == (0.3, "float32")
    assert ShallowGranularFlow(make_grid()).options == NumericalOptions()


def sloping_grid_with_friction_field():
    grid = make_grid((8, 9))
    grid.at_node["topographic__elevation"][:] = -0.5 * grid.x_of_node
    grid.at_node["granular_flow__depth"][grid.core_nodes] = 0.5
    grid.add_field("friction", np.where(grid.x_of_node < 8.0, 10.0, 30.0), at="node")
    return grid


def test_a_friction_map_may_be_given_as_a_field_name():
    by_name, by_array = sloping_grid_with_friction_field(), sloping_grid_with_friction_field()
    named = ShallowGranularFlow(by_name, basal_friction_angle="friction")
    given = ShallowGranularFlow(by_array, basal_friction_angle=by_array.at_node["friction"])
    np.testing.assert_array_equal(
        named.parameters["basal_friction_angle"], by_name.at_node["friction"]
    )
    by_name.at_node["friction"][:] = 0.0  # read when the component is made
    for flow in (named, given):
        flow.run_one_step(0.5)
    for field in ("granular_flow__depth", "granular_flow__x_velocity"):
        np.testing.assert_array_equal(by_name.at_node[field], by_array.at_node[field])


def test_a_missing_friction_field_is_named():
    grid = sloping_grid_with_friction_field()
    with pytest.raises(ValueError, match="voellmy_xi: the grid has no field 'xi' at nodes"):
        ShallowGranularFlow(grid, basal_friction="voellmy", voellmy_xi="xi")
    # A string that is the value of a setting, not a quantity, is no field name.
    flow = ShallowGranularFlow(grid, switch="componentwise")
    assert flow.parameters["rheology_switch"] == "componentwise"


def test_advances_exactly_dt_and_tracks_time():
    grid = make_grid((8, 9))
    grid.at_node["topographic__elevation"][:] = -0.5 * grid.x_of_node
    grid.at_node["granular_flow__depth"][grid.core_nodes] = 0.5
    flow = ShallowGranularFlow(grid, basal_friction_angle=10.0)
    for _ in range(3):
        flow.run_one_step(0.7)
    assert flow.elapsed_time == pytest.approx(2.1, abs=1e-15)
    assert flow.substeps > 3
    assert 0.0 < flow.last_substep <= 0.7
    assert flow.calc_time_step() > 0.0
    flow.run_one_step(0.0)
    assert flow.elapsed_time == pytest.approx(2.1, abs=1e-15)


def test_asking_for_the_time_step_changes_nothing():
    """calc_time_step is a query: the run is the same to the bit with or without it
    (it once desingularised the state again, which damps the films at the edges)."""

    def run(ask):
        grid = make_grid((12, 16))
        grid.at_node["topographic__elevation"][:] = -0.6 * grid.x_of_node
        depth = grid.at_node["granular_flow__depth"]
        depth[grid.core_nodes] = np.exp(-((grid.x_of_node[grid.core_nodes] - 4.0) ** 2))
        flow = ShallowGranularFlow(grid, basal_friction_angle=15.0)
        for _ in range(5):
            if ask:
                flow.calc_time_step()
            flow.run_one_step(0.3)
        names = ("granular_flow__depth", "granular_flow__x_velocity", "granular_flow__y_velocity")
        return [grid.at_node[name].copy() for name in names]

    films = run(False)[0]
    assert np.any((films > 0.0) & (films < 1e-3))
    for asked, not_asked in zip(run(True), run(False), strict=True):
        np.testing.assert_array_equal(asked, not_asked)


def test_dry_grid_is_a_no_op():
    grid = make_grid()
    flow = ShallowGranularFlow(grid)
    flow.run_one_step(10.0)
    assert flow.substeps == 1
    assert flow.total_volume == 0.0
    assert flow.calc_time_step() == math.inf


def test_hazard_maps():
    grid = make_grid((8, 20))
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid.at_node["topographic__elevation"][:] = -0.6 * grid.x_of_node
    depth = grid.at_node["granular_flow__depth"]
    depth[grid.core_nodes[grid.x_of_node[grid.core_nodes] < 7.0]] = 0.5
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction_angle=15.0, density=1800.0
    )
    speeds = []
    for _ in range(8):
        flow.run_one_step(0.5)
        u = grid.at_node["granular_flow__x_velocity"]
        v = grid.at_node["granular_flow__y_velocity"]
        slope = 0.6  # the 3-D speed includes the vertical component u * slope
        deep = grid.at_node["granular_flow__depth"] > 0.01  # the arrival depth
        speeds.append(np.where(deep, np.sqrt(u**2 + v**2 + (u * slope) ** 2), 0.0))
    peak = np.max(speeds, axis=0)
    assert np.all(grid.at_node["granular_flow__max_speed"] >= peak - 1e-12)
    # Films never deeper than the arrival depth have no peak speed.
    never_deep = grid.at_node["granular_flow__max_depth"] <= 0.01
    assert np.any(never_deep)
    assert np.all(grid.at_node["granular_flow__max_speed"][never_deep] == 0.0)
    np.testing.assert_allclose(
        grid.at_node["granular_flow__max_pressure"],
        1800.0 * grid.at_node["granular_flow__max_speed"] ** 2,
    )
    arrival = grid.at_node["granular_flow__arrival_time"]
    released = grid.core_nodes[grid.x_of_node[grid.core_nodes] < 7.0]
    assert np.all(arrival[released] == 0.0)
    reached = np.isfinite(arrival)
    assert np.all(grid.at_node["granular_flow__max_depth"][reached] > 0.01)
    assert np.all(np.isnan(arrival[~reached]))
    far = grid.core_nodes[grid.x_of_node[grid.core_nodes] > 20.0]
    assert np.all(arrival[far][np.isfinite(arrival[far])] > 0.0)


def test_changes_of_the_dem_and_of_boundaries_are_picked_up():
    grid = make_grid((8, 12))
    grid.at_node["granular_flow__depth"][grid.core_nodes] = 0.5
    flow = ShallowGranularFlow(grid, rheology="hydraulic", basal_friction_angle=20.0)
    flow.run_one_step(1.0)
    assert np.all(grid.at_node["granular_flow__x_velocity"] == 0.0)  # flat: at rest
    z = grid.at_node["topographic__elevation"]
    z[:] = -np.tan(np.radians(40.0)) * grid.x_of_node  # tilt beyond the friction angle
    flow.run_one_step(1.0)
    assert grid.at_node["granular_flow__x_velocity"].max() > 1.0
    assert flow.volume_outflow > 0.0  # the right edge is open
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    lost = flow.volume_outflow
    flow.run_one_step(1.0)
    assert flow.volume_outflow == lost
