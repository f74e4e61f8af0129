"""Bed entrainment: conservation, the McDougall-Hungr growth, momentum, the default path, input.

Every case is small (at most 5 x 100 nodes) so that it runs in seconds once
the kernels are compiled.
"""

import math

import numpy as np
import pytest
from landlab import NodeStatus
from landlab import RasterModelGrid

from landlab_granularflow import McDougallHungr
from landlab_granularflow import NumericalInstabilityError
from landlab_granularflow import Recorder
from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow import dataset_to_grid
from landlab_granularflow import read_run
from landlab_granularflow import runner
from landlab_granularflow.bed_erosion import ERODED_FIELD
from landlab_granularflow.bed_erosion import SOIL_FIELD
from landlab_granularflow.ensemble.distributions import Uniform
from landlab_granularflow.ensemble.members import NUMERIC_PARAMETERS
from landlab_granularflow.ensemble.members import Ensemble
from landlab_granularflow.io.checkpoint import read_checkpoint
from landlab_granularflow.io.checkpoint import write_checkpoint
from landlab_granularflow.model_table import ConfigError
from landlab_granularflow.model_table import build_component_keywords
from landlab_granularflow.solver import OPEN
from landlab_granularflow.solver import erosion
from tests.helpers import periodic_channel
from tests.test_bad_input import CONFIG
from tests.test_bad_input import edited
from tests.test_bad_input import slope_grid
from tests.test_bad_input import write_raster
from tests.test_resume import assert_same_run

STATE_FIELDS = ("granular_flow__depth", "granular_flow__x_velocity", "granular_flow__y_velocity")
#: An [entrainment] table for the run file of tests.test_bad_input.
ENTRAINMENT = '[entrainment]\nlaw = "hungr"\ngrowth_rate = 0.02\nsoil_depth = 1.0\n'
LAWS = {
    "hungr": {"growth_rate": 0.02},
    "shear_stress": {"critical_shear_stress": 500.0, "erosion_energy": 200.0},
}


def closed_slope(soil=2.0, shape=(14, 30)):
    """A walled 1 m raster on a 20 degree DEM slope with a 1 m thick slab up-slope."""
    grid = RasterModelGrid(shape, xy_spacing=1.0)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    x, y = grid.x_of_node, grid.y_of_node
    grid.add_field("topographic__elevation", np.tan(np.radians(20.0)) * (30.0 - x), at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    core = grid.status_at_node == NodeStatus.CORE
    depth[core & (x > 2.0) & (x < 9.0) & (np.abs(y - 6.5) < 4.0)] = 1.0
    grid.add_field(SOIL_FIELD, np.broadcast_to(soil, x.shape).astype(float), at="node")
    return grid


@pytest.mark.parametrize("bed_density", [None, 1600.0])
@pytest.mark.parametrize("law", sorted(LAWS))
def test_a_closed_box_conserves_mass_with_the_bed(law, bed_density):
    # A strip of thin soil that the flow strips bare, the rest deep.
    grid = closed_slope()
    soil = grid.at_node[SOIL_FIELD]
    soil[(grid.x_of_node > 10.0) & (grid.x_of_node < 14.0)] = 0.002
    z0, soil0 = grid.at_node["topographic__elevation"].copy(), soil.copy()
    flow = ShallowGranularFlow(
        grid, basal_friction_angle=15.0, entrainment=law, bed_density=bed_density, **LAWS[law]
    )
    ratio = (bed_density or 2000.0) / 2000.0
    released = flow.total_volume
    eroded = grid.at_node[ERODED_FIELD]
    for _ in range(4):
        flow.run_one_step(0.75)
        bed_volume = float(np.sum(eroded)) * grid.dx * grid.dy
        assert bed_volume > 0.0
        # Flow gained = eroded bed by mass, and = the component's entrained volume.
        assert flow.total_volume - released == pytest.approx(bed_volume * ratio, rel=1e-10)
        assert flow.entrained_volume == pytest.approx(bed_volume * ratio, rel=1e-10)
        assert np.all(soil >= 0.0)
        np.testing.assert_allclose(z0 - grid.at_node["topographic__elevation"], eroded, atol=1e-13)
        np.testing.assert_allclose(soil0 - soil, eroded, atol=1e-13)
    # The thin strip is stripped to bare rock, and no deeper.
    strip = (soil0 == 0.002) & (eroded > 0.0)
    assert np.any(soil[strip] == 0.0)
    assert np.all(eroded[strip] <= 0.002 * (1.0 + 1e-12))
    assert flow.parameters["entrainment"] == law
    assert flow.parameters["entrainment_bed_density"] == (bed_density or 2000.0)


@pytest.mark.parametrize("on_dem", [False, True])
def test_hungr_growth_is_exponential_in_the_distance_travelled(on_dem):
    # A block on a 30 degree plane (the reference plane, or a DEM), held by
    # Coulomb friction with tan(delta) = tan(theta): friction balances
    # gravity. The eroded material joins at rest (the speed falls as the
    # block grows), so the distance is the integral of the mass-weighted
    # mean 3-D speed.
    theta, growth_rate = 30.0, 0.02
    slope = math.tan(math.radians(theta))
    grid = RasterModelGrid((5, 100), xy_spacing=1.0)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid.add_field("topographic__elevation", slope * (100.0 - grid.x_of_node) * on_dem)
    core = grid.status_at_node == NodeStatus.CORE
    block = core & (grid.x_of_node >= 5.0) & (grid.x_of_node < 20.0)
    grid.add_zeros("granular_flow__depth", at="node")[block] = 1.0
    # 8 m/s along the bed; on the DEM the field is the horizontal component.
    along = math.cos(math.radians(theta)) if on_dem else 1.0
    grid.add_zeros("granular_flow__x_velocity", at="node")[block] = 8.0 * along
    grid.add_full(SOIL_FIELD, 10.0, at="node")
    plane = {} if on_dem else {"reference_slope": theta}
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction_angle=theta, entrainment="hungr",
        growth_rate=growth_rate, centripetal_friction=False, **plane,
    )  # fmt: skip
    u, v = (grid.at_node[name] for name in STATE_FIELDS[1:])

    def mean_speed():
        thickness = flow.vertical_thickness
        return float(np.sum(thickness * np.hypot(u, v)) / np.sum(thickness)) / along

    released, distance, speed, interval = flow.total_volume, 0.0, mean_speed(), 0.05
    for _ in range(60):
        flow.run_one_step(interval)
        new_speed = mean_speed()
        distance += 0.5 * (speed + new_speed) * interval
        speed = new_speed
    growth = flow.total_volume / released
    # 3 s: 19.4 m travelled, the volume grown by 47 %; the error measured
    # 6e-5 on the reference plane, 2.1e-3 on the DEM (whose eroded trench
    # steepens the bed that the speeds are measured on).
    assert distance > 19.0 and growth > 1.45
    assert growth == pytest.approx(math.exp(growth_rate * distance), rel=1e-2)
    assert growth == pytest.approx(math.exp(growth_rate * distance), rel=3e-3 if on_dem else 2e-4)


def uniform_layer(law, theta=30.0, **parameters):
    """A uniform layer 1 m thick at 5 m/s on a periodic 30 degree plane, friction = gravity."""
    grid = periodic_channel(20, 1.0)
    core = grid.status_at_node == NodeStatus.CORE
    grid.at_node["granular_flow__depth"][core] = 1.0
    grid.add_zeros("granular_flow__x_velocity", at="node")[core] = 5.0
    grid.add_full(SOIL_FIELD, 10.0, at="node")
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction_angle=theta, reference_slope=theta,
        entrainment=law, **parameters,
    )  # fmt: skip
    return grid, flow, core


def test_uniform_layer_grows_linearly_in_time_at_constant_momentum():
    # dV/dt = E_s |q| A and q does not change: V = V0 (1 + E_s q t / H0) exactly.
    grid, flow, core = uniform_layer("hungr", growth_rate=0.01)
    released = flow.total_volume
    for _ in range(6):
        flow.run_one_step(0.5)
        depth, u = (grid.at_node[name][core] for name in STATE_FIELDS[:2])
        assert flow.total_volume / released == pytest.approx(
            1.0 + 0.01 * 5.0 * flow.elapsed_time, rel=1e-12
        )
        np.testing.assert_allclose(depth * u, 5.0, rtol=1e-12)
        assert np.ptp(depth) == 0.0


def test_shear_stress_law_takes_the_basal_stress_from_the_friction_projection():
    # Coulomb friction balancing gravity: tau_b = rho g sin(theta) h, and with
    # H u = q fixed the bed is lowered at rho g sin(theta) q / (e_b rho_bed).
    grid, flow, core = uniform_layer(
        "shear_stress", critical_shear_stress=0.0, erosion_energy=5000.0, bed_density=1800.0
    )
    flow.run_one_step(1.0)
    rate = 2000.0 * 9.81 * math.sin(math.radians(30.0)) * 5.0 / (5000.0 * 1800.0)
    np.testing.assert_allclose(grid.at_node[ERODED_FIELD][core], rate * 1.0, rtol=1e-12)
    np.testing.assert_allclose(
        grid.at_node["granular_flow__depth"][core], 1.0 + rate * 1800.0 / 2000.0, rtol=1e-12
    )
    # A bed stronger than the stress (9.8 kPa) is not eroded.
    grid, flow, core = uniform_layer("shear_stress", critical_shear_stress=9900.0)
    flow.run_one_step(1.0)
    assert np.all(grid.at_node[ERODED_FIELD] == 0.0)


def test_entrainment_keeps_the_momentum_on_a_frictionless_flat():
    # A periodic channel, a hump on a uniform layer moving at 2 m/s: within a
    # call the bed of the geometry is flat and entrainment adds mass at rest.
    # (The next call feels the slopes of the unevenly eroded bed.)
    grid = periodic_channel(30, 1.0)
    core = grid.status_at_node == NodeStatus.CORE
    hump = 1.0 + 0.5 * np.exp(-((grid.x_of_node - 10.0) ** 2) / 8.0)
    grid.at_node["granular_flow__depth"][core] = hump[core]
    grid.add_zeros("granular_flow__x_velocity", at="node")[core] = 2.0
    grid.add_full(SOIL_FIELD, 10.0, at="node")
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction_angle=0.0, entrainment="hungr",
        growth_rate=0.05,
    )  # fmt: skip

    def momentum():
        return [float(np.sum((flow.vertical_thickness * grid.at_node[name])[core])) for name in
                STATE_FIELDS[1:]]  # fmt: skip

    before = momentum()
    released = flow.total_volume
    flow.run_one_step(2.0)
    assert flow.total_volume / released == pytest.approx(1.2, rel=1e-12)  # 1 + E_s |q| t / H
    assert momentum()[0] == pytest.approx(before[0], rel=1e-14)
    assert abs(momentum()[1]) < 1e-14 * before[0]


def fields_after(entrainment, soil, **parameters):
    grid = closed_slope(soil=soil)
    flow = ShallowGranularFlow(
        grid, basal_friction_angle=15.0, entrainment=entrainment, **parameters
    )
    for _ in range(3):
        flow.run_one_step(0.5)
    return grid, flow


def test_the_erosion_kernels_list_the_moving_cells_and_stop_at_the_layer():
    # Nine nodes in two segments, [1, 4) and [6, 8); node 3 is open, node 6 still.
    segments = np.array([[1, 4], [6, 8]])
    u = np.array([5.0, 1.0, 0.0, 3.0, 5.0, 5.0, 0.0, 2.0, 5.0])
    v = np.zeros(9)
    v[2] = 4.0
    kind = np.zeros(9, dtype=np.int8)
    kind[3] = OPEN
    slope_x, slope_y, cosine = np.full(9, 0.5), np.zeros(9), np.full(9, 0.9)
    thickness = np.arange(9.0)
    nodes, moving = np.empty(9, dtype=np.intp), [np.empty(9) for _ in range(4)]
    count = erosion.moving_cells(segments, u, v, kind, slope_x, slope_y, cosine, thickness,
                                 nodes, *moving[:3])  # fmt: skip
    assert count == 3 and nodes[:3].tolist() == [1, 2, 7]
    assert moving[0][:3].tolist() == [1.0, 2.0, 7.0] and moving[2][:3].tolist() == [0.9] * 3
    # w = u db/dx: the speeds are sqrt(1 + 0.25), 4 and sqrt(4 + 1) m/s.
    assert moving[1][:3].tolist() == [math.sqrt(1.25), 4.0, math.sqrt(5.0)]
    # 0.1 m/s for 0.5 s at node 1, nothing at 2, 1 m/s at 7 stopped by the 0.2 m layer.
    soil, bed, z, eroded = np.ones(9), np.zeros(9), np.full(9, 10.0), np.zeros(9)
    soil[7] = 0.2
    rate = np.array([0.1, 0.0, 1.0])
    count = erosion.erode_bed(nodes[:3], rate, 0.5, 2.0, soil, thickness, bed, z, eroded,
                              moving[3])  # fmt: skip
    assert count == 2 and moving[3][:2].tolist() == [0.05, 0.2]
    assert thickness[[1, 2, 7]].tolist() == [1.1, 2.0, 7.4]
    assert eroded[[1, 2, 7]].tolist() == [0.05, 0.0, 0.2] and soil[[1, 7]].tolist() == [0.95, 0.0]
    assert bed[[1, 7]].tolist() == [-0.05, -0.2] and z[[1, 7]].tolist() == [9.95, 9.8]


@pytest.mark.parametrize("law", sorted(LAWS))
def test_no_erodible_layer_changes_nothing_bitwise(law):
    grid, flow = fields_after(None, 0.0)
    eroding_grid, eroding = fields_after(law, 0.0, **LAWS[law])
    assert eroding.substeps == flow.substeps
    for name in grid.at_node:
        np.testing.assert_array_equal(eroding_grid.at_node[name], grid.at_node[name], err_msg=name)
    assert np.all(eroding_grid.at_node[ERODED_FIELD] == 0.0)
    assert eroding.entrained_volume == 0.0
    assert ERODED_FIELD not in grid.at_node  # the default path adds no field


def test_deposit_lays_the_flow_into_the_landscape_by_mass():
    grid = closed_slope()
    z0 = grid.at_node["topographic__elevation"].copy()
    flow = ShallowGranularFlow(
        grid, basal_friction_angle=30.0, entrainment="hungr", growth_rate=0.01,
        bed_density=2500.0,
    )  # fmt: skip
    released = flow.total_volume
    for _ in range(4):
        flow.run_one_step(1.0)
    soil = grid.at_node[SOIL_FIELD].copy()
    z = grid.at_node["topographic__elevation"].copy()
    thickness = flow.vertical_thickness
    volume = flow.total_volume
    laid = flow.deposit()
    assert laid == pytest.approx(volume * 2000.0 / 2500.0, rel=1e-12)
    np.testing.assert_allclose(
        grid.at_node["topographic__elevation"] - z, thickness * 0.8, rtol=1e-12, atol=1e-14
    )
    np.testing.assert_allclose(grid.at_node[SOIL_FIELD] - soil, thickness * 0.8, atol=1e-14)
    for name in STATE_FIELDS:
        assert np.all(grid.at_node[name] == 0.0)
    assert flow.total_volume == 0.0
    # The bed's mass is back where it was: eroded rock and soil, and the flow.
    change = float(np.sum(grid.at_node["topographic__elevation"] - z0))
    assert change * 2500.0 == pytest.approx(released * 2000.0, rel=1e-12)
    # The next step runs on the new surface and finds no flow.
    flow.run_one_step(1.0)
    assert flow.total_volume == 0.0


def test_bad_input_is_named():
    grid = closed_slope()
    grid.at_node.pop(SOIL_FIELD)
    with pytest.raises(ValueError, match="no field 'soil__depth'"):
        ShallowGranularFlow(grid, entrainment="hungr")
    grid = closed_slope()
    cases = [
        ({"entrainment": "hungr", "growth_rate": -0.01}, "growth_rate must be a number >= 0"),
        (
            {"entrainment": "shear_stress", "critical_shear_stress": -1.0},
            "critical_shear_stress must be a number >= 0",
        ),
        ({"entrainment": "shear_stress", "erosion_energy": 0.0}, "erosion_energy must be"),
        ({"entrainment": "hungr", "bed_density": -1.0}, "bed_density must be a positive"),
        ({"entrainment": "hungry"}, r"unknown entrainment 'hungry'; choose one of \['hungr'"),
        ({"growth_rate": 0.01}, "growth_rate: a parameter of entrainment laws, but entrainment"),
        (
            {"entrainment": McDougallHungr(), "growth_rate": 0.01},
            r"growth_rate: .* entrainment is McDougallHungr\(...\)",
        ),
        (
            {"entrainment": "hungr", "erosion_energy": 10.0},
            "erosion_energy: not a parameter of entrainment 'hungr'",
        ),
        (
            {"entrainment": "hungr", "growth_rat": 0.01},
            r"growth_rat: unknown keyword \(did you mean growth_rate\?\)",
        ),
        (
            {"entrainment": "hungr", "growth_rate": np.ones(3)},
            "entrainment map growth_rate has 3 values for 420 nodes",
        ),
    ]
    for keywords, message in cases:
        with pytest.raises(ValueError, match=message):
            ShallowGranularFlow(grid, **keywords)
    grid.at_node[SOIL_FIELD][40] = -0.5
    with pytest.raises(ValueError, match=r"soil__depth must be finite and >= 0 m .* node 40"):
        ShallowGranularFlow(grid, entrainment="hungr")
    grid.at_node[SOIL_FIELD][40] = 0.5
    flow = ShallowGranularFlow(grid, entrainment="hungr")
    grid.at_node[SOIL_FIELD][41] = np.nan  # a driver's edit between calls
    with pytest.raises(ValueError, match="the first is node 41"):
        flow.run_one_step(0.1)


def test_a_growth_rate_map_erodes_only_where_it_is_positive():
    grid = closed_slope()
    erodible = grid.x_of_node < 12.0
    flow = ShallowGranularFlow(
        grid, basal_friction_angle=15.0, entrainment="hungr",
        growth_rate=np.where(erodible, 0.02, 0.0),
    )  # fmt: skip
    for _ in range(3):
        flow.run_one_step(0.75)
    eroded = grid.at_node[ERODED_FIELD]
    assert np.any(eroded[erodible] > 0.0)
    assert np.all(eroded[~erodible] == 0.0)


def test_a_call_that_breaks_down_leaves_the_bed_as_it_was():
    grid = closed_slope()
    flow = ShallowGranularFlow(grid, basal_friction_angle=15.0, entrainment="hungr")
    flow.run_one_step(0.5)
    before = {name: grid.at_node[name].copy() for name in grid.at_node}
    volume, entrained = flow.total_volume, flow.entrained_volume
    solver = flow._link.solver
    erode, calls = solver.after_step, []

    def erode_then_break(solver, dt):
        erode(solver, dt)  # the bed is lowered, then the run breaks down
        calls.append(dt)
        if len(calls) == 5:
            raise NumericalInstabilityError("a test's breakdown", 0.75, 100)

    solver.after_step = erode_then_break
    with pytest.raises(NumericalInstabilityError, match="a test's breakdown"):
        flow.run_one_step(0.5)
    for name in (*STATE_FIELDS, "topographic__elevation", SOIL_FIELD, ERODED_FIELD):
        np.testing.assert_array_equal(grid.at_node[name], before[name], err_msg=name)
    assert flow.entrained_volume == entrained
    solver.after_step = erode
    flow.run_one_step(0.5)  # goes on from the fields and the bed at t = 0.5 s
    eroded = float(np.sum(grid.at_node[ERODED_FIELD])) * grid.dx * grid.dy
    assert flow.total_volume - volume == pytest.approx(eroded - entrained, rel=1e-10)


def test_a_recorded_run_keeps_the_eroded_depth_and_the_law(tmp_path):
    grid = closed_slope()
    flow = ShallowGranularFlow(
        grid, basal_friction_angle=15.0, entrainment="shear_stress", bed_density=1800.0,
        **LAWS["shear_stress"],
    )  # fmt: skip
    z0 = grid.at_node["topographic__elevation"].copy()
    recorder = Recorder(flow, interval=0.5, fields=[*STATE_FIELDS, ERODED_FIELD])
    recorder.run(1.5)
    recorder.to_netcdf(tmp_path / "run.nc")
    ds = read_run(tmp_path / "run.nc")
    eroded = grid.at_node[ERODED_FIELD].reshape(grid.shape)
    np.testing.assert_array_equal(ds["final_erosion"].values, eroded)
    np.testing.assert_array_equal(ds["eroded_depth"].values[-1], eroded)  # the last frame
    assert ds["final_erosion"].attrs["units"] == "m"
    # The elevation map is the bed at the start of the recording.
    np.testing.assert_array_equal(ds["elevation"].values, z0.reshape(grid.shape))
    assert ds.attrs["parameter_entrainment"] == "shear_stress"
    assert ds.attrs["parameter_entrainment_erosion_energy"] == 200.0
    assert ds.attrs["parameter_entrainment_bed_density"] == 1800.0
    assert "entrainment_critical_shear_stress: Pa" in ds.attrs["attribute_units"]


def test_the_streamed_file_holds_the_volumes_and_the_erosion_at_every_frame(tmp_path):
    grid = closed_slope()
    grid.status_at_node[grid.nodes_at_right_edge] = NodeStatus.FIXED_VALUE  # open down-slope
    z0 = grid.at_node["topographic__elevation"].reshape(grid.shape).copy()
    flow = ShallowGranularFlow(
        grid, basal_friction_angle=10.0, entrainment="hungr", growth_rate=0.02,
        bed_density=1600.0,
    )  # fmt: skip
    released, path = flow.total_volume, tmp_path / "run.nc"
    with Recorder(flow, interval=0.5, fields=[*STATE_FIELDS, ERODED_FIELD], path=path) as rec:
        rec.run(2.0)
        early = read_run(path)  # as a run killed now leaves it
        eroded_then = grid.at_node[ERODED_FIELD].copy()
        rec.run(3.0)
    ds = read_run(path)
    volume, outflow, entrained = (
        ds[name].values for name in ("volume", "outflow_volume", "entrained_volume")
    )
    assert entrained[-1] == flow.entrained_volume == ds.attrs["entrained_volume"]
    assert outflow[-1] == flow.volume_outflow and volume[-1] == flow.total_volume
    assert entrained[0] == outflow[0] == 0.0 and volume[0] == released
    # Both grow: the bed adds a fifth of the release or more, and some leaves.
    assert entrained[-1] > 0.2 * released and outflow[-1] > 0.05 * released
    assert np.all(np.diff(entrained) > 0.0) and np.all(np.diff(outflow) >= 0.0)
    # released + entrained - outflow = on the grid, at every frame.
    np.testing.assert_allclose(volume, released + entrained - outflow, rtol=1e-12, atol=0.0)
    for name in ("volume", "outflow_volume", "entrained_volume"):
        assert ds[name].dims == ("time",) and ds[name].attrs["units"] == "m3", name
        np.testing.assert_array_equal(early[name].values, ds[name].values[:5], err_msg=name)
    # The eroded depth at every frame; the elevation map stays the bed at the start.
    frames = ds["eroded_depth"].values
    np.testing.assert_array_equal(frames[4], eroded_then.reshape(grid.shape))
    np.testing.assert_array_equal(frames[-1], ds["final_erosion"].values)
    assert np.all(np.diff(frames, axis=0) >= 0.0) and frames[0].max() == 0.0
    np.testing.assert_array_equal(ds["elevation"].values, z0)
    np.testing.assert_array_equal(early["elevation"].values, z0)
    # A grid rebuilt at a frame has that frame's erosion, not the final map.
    np.testing.assert_array_equal(dataset_to_grid(ds, 4).at_node[ERODED_FIELD], eroded_then)


def test_run_files_refuse_entrainment_by_name():
    with pytest.raises(ConfigError, match=r"\[model\] entrainment belongs in an \[entrainment\]"):
        build_component_keywords({"entrainment": "hungr", "growth_rate": 0.01})


@pytest.fixture
def config(tmp_path):
    """The run file of tests.test_bad_input, its rasters beside it."""
    grid = slope_grid()
    for name, field in (("dem", "topographic__elevation"), ("release", "thickness")):
        write_raster(tmp_path / f"{name}.asc", grid, field)
    path = tmp_path / "run.toml"
    path.write_text(CONFIG)
    return path


def test_a_run_file_with_an_entrainment_table(config, tmp_path):
    edited(config, ("[run]", ENTRAINMENT + "\n[run]"))
    summary = runner.run(config, tmp_path / "out")
    assert summary["entrained"] > 0.05 * summary["released"]
    # What the bed added is in the balance, not an error of it.
    assert summary["volume_error"] < 1e-10
    ds = read_run(tmp_path / "out" / "run.nc")
    assert ds.attrs["parameter_entrainment"] == "hungr"
    assert ds.attrs["parameter_entrainment_growth_rate"] == 0.02
    assert float(ds["final_erosion"].max()) > 0.0


class Interrupted(Exception):
    """The end of a run interrupted by a test."""


def test_an_interrupted_run_with_entrainment_resumes_bit_for_bit(config, tmp_path):
    edited(config, ("[run]", ENTRAINMENT + "\n[run]"), ("duration = 2.0", "duration = 4.0"),
           ("output_interval = 1.0", "output_interval = 0.5"),
           ("maps = false", "maps = false\ncheckpoint_interval = 0.0"))  # at every frame
    whole = runner.run(config, tmp_path / "whole")

    def interrupt(elapsed, duration):
        if elapsed >= 1.5:  # after the frame and the checkpoint of 1.5 s
            raise Interrupted

    folder = tmp_path / "out"
    with pytest.raises(Interrupted):
        runner.run(config, folder, progress=interrupt)
    assert read_run(folder / "run.nc")["time"].values.tolist() == [0.0, 0.5, 1.0, 1.5]
    resumed = runner.run(config, folder, resume=True)
    assert resumed["resumed_from"] == 1.5
    reference = read_run(tmp_path / "whole" / "run.nc")
    assert_same_run(read_run(folder / "run.nc"), reference)
    for name in ("deposited", "entrained", "outflow", "steps", "runout_length", "max_speed"):
        assert resumed[name] == whole[name], name
    # The bed went on eroding after the checkpoint, a third of the release in all.
    entrained = reference["entrained_volume"].values
    assert entrained[-1] > entrained[3] > 0.0 and entrained[-1] > 0.3 * whole["released"]


def test_a_recorder_resumes_an_entraining_run_from_its_checkpoint(tmp_path):
    # Frames past the checkpoint on disk, as a run killed between the two leaves them.
    def made():
        grid = closed_slope()
        grid.status_at_node[grid.nodes_at_right_edge] = NodeStatus.FIXED_VALUE
        return ShallowGranularFlow(
            grid, basal_friction_angle=10.0, entrainment="hungr", growth_rate=0.02
        )

    fields, path, checkpoint = [*STATE_FIELDS, ERODED_FIELD], tmp_path / "run.nc", tmp_path / "c.nc"
    whole = made()
    with Recorder(whole, interval=0.5, fields=fields, path=tmp_path / "whole.nc") as recorder:
        recorder.run(4.0)
    flow = made()
    recorder = Recorder(flow, interval=0.5, fields=fields, path=path)
    recorder.run(1.5)
    write_checkpoint(flow, checkpoint)
    recorder.run(1.0)
    again = made()
    read_checkpoint(again, checkpoint)
    # The counter of the checkpoint's time (1.5 s), the file's frame of then.
    assert again.entrained_volume == read_run(path)["entrained_volume"].values[3] > 0.0
    with Recorder.resume(again, path) as resumed:
        resumed.run(2.5)
    assert_same_run(read_run(path), read_run(tmp_path / "whole.nc"))
    for name in ("topographic__elevation", SOIL_FIELD, ERODED_FIELD, *STATE_FIELDS):
        np.testing.assert_array_equal(again.grid.at_node[name], whole.grid.at_node[name], name)
    assert again.entrained_volume == whole.entrained_volume > 15.0  # m3; 51 m3 released
    assert again.substeps == whole.substeps and whole.volume_outflow > 0.0
    np.testing.assert_array_equal(again.initial_elevation, whole.initial_elevation)
    # A checkpoint of a run with entrainment is not one of a run without.
    plain = ShallowGranularFlow(closed_slope(), basal_friction_angle=10.0)
    with pytest.raises(ValueError, match="c.nc' is of a run with entrainment, the compo"):
        read_checkpoint(plain, checkpoint)


def test_a_soil_raster_is_the_erodible_layer_and_nodata_none(config):
    grid = slope_grid()
    grid.add_field("soil", np.where(grid.x_of_node < 20.0, 1.0, 0.5), at="node")
    write_raster(config.parent / "soil.asc", grid, "soil", nodata_at=[30])
    edited(config, ("[run]", ENTRAINMENT.replace("1.0", '"soil.asc"') + "\n[run]"))
    built, flow, _ = runner.build_run(runner.load_config(config))
    expected = grid.at_node["soil"].copy()
    expected[30] = 0.0
    np.testing.assert_array_equal(built.at_node[SOIL_FIELD], expected)
    assert flow.entrainment.parameters()["growth_rate"] == 0.02


@pytest.mark.parametrize(
    "table, message",
    [
        ('law = "hungry"\nsoil_depth = 1.0', r"\[entrainment\] needs a law, one of \['hungr'"),
        ('law = "hungr"', r"\[entrainment\] needs soil_depth, the erodible layer"),
        ('law = "hungr"\nsoil_depth = 1.0\ngrowth_rate = "fast"', "growth_rate must be a number"),
        ('law = "hungr"\nsoil_depth = 1.0\ngrowth_rate = -0.1', "growth_rate must be a number >="),
        ('law = "hungr"\nsoil_depth = 1.0\nerosion_energy = 5.0', "erosion_energy: not a param"),
        ('law = "hungr"\nsoil_depth = 1.0\ndepth = 5.0', "depth: not a parameter of entrainment"),
    ],
)
def test_a_bad_entrainment_table_is_named(config, table, message):
    edited(config, ("[run]", f"[entrainment]\n{table}\n\n[run]"))
    with pytest.raises(ConfigError, match=message):
        runner.load_config(config)


def test_an_ensemble_varies_the_entrainment_table(config):
    edited(config, ("[run]", ENTRAINMENT + "\n[run]"))
    ensemble = Ensemble(config, {"growth_rate": Uniform(0.01, 0.03)}, size=3, seed=1)
    rates = [member.config.entrainment["growth_rate"] for member in ensemble.members]
    assert rates == [member.parameters["growth_rate"] for member in ensemble.members]
    assert all(0.01 <= rate <= 0.03 for rate in rates) and len(set(rates)) == 3
    assert all(m.config.entrainment["soil_depth"] == 1.0 for m in ensemble.members)
    _, flow, _ = runner.build_run(ensemble.members[2].config)
    assert flow.entrainment.parameters()["growth_rate"] == rates[2]
    assert NUMERIC_PARAMETERS["growth_rate"] == ("m-1", "Entrainment growth rate E_s")
    with pytest.raises(ValueError, match="erosion_energy: not a parameter of entrainment 'hungr'"):
        Ensemble(config, {"erosion_energy": Uniform(100.0, 200.0)}, size=2)
    with pytest.raises(ValueError, match="growth_rate must be a number >= 0"):
        Ensemble(config, members=[{"growth_rate": 0.01}, {"growth_rate": -0.01}])


def test_an_ensemble_needs_the_entrainment_table_it_varies(config):
    with pytest.raises(ValueError, match="growth_rate: a parameter of bed entrainment, but the"):
        Ensemble(config, {"growth_rate": Uniform(0.01, 0.03)}, size=2)
