"""The NetCDF recorder and reader: exact times, a bit-identical round trip, CF metadata."""

import math
import re
import sys

import netCDF4
import numpy as np
import pytest
import xarray as xr
from landlab import RasterModelGrid

import landlab_granularflow
from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.io.netcdf import HAZARD_VARIABLES
from landlab_granularflow.io.netcdf import Recorder
from landlab_granularflow.io.netcdf import dataset_to_grid
from landlab_granularflow.io.netcdf import read_run
from landlab_granularflow.io.netcdf import run_parameters
from landlab_granularflow.io.netcdf import write_run

SHAPE = (30, 40)
SPACING = 2.0
SLOPE = 30.0
INTERVAL = 0.25
DURATION = 3.0


def slope_grid():
    """A 30 x 40 grid of 2 m cells on a 30 degree slope falling to +x, walls at the
    top, bottom and left, open at the right, with a paraboloid release at x = 16 m."""
    grid = RasterModelGrid(SHAPE, xy_spacing=SPACING, xy_of_lower_left=(500.0, 1000.0))
    grid.set_closed_boundaries_at_grid_edges(False, True, True, True)
    x, y = grid.x_of_node - 500.0, grid.y_of_node - 1000.0
    grid.add_field("topographic__elevation", math.tan(math.radians(SLOPE)) * (80.0 - x),
                   at="node", units="m")  # fmt: skip
    depth = grid.add_zeros("granular_flow__depth", at="node", units="m")
    cap = 2.0 * (1.0 - (np.hypot(x - 16.0, y - 30.0) / 8.0) ** 2)
    depth[grid.core_nodes] = np.maximum(cap[grid.core_nodes], 0.0)
    return grid


def friction_map(grid):
    """Bed friction angle, degrees: 20 on the slope, 28 below x = 60 m."""
    return np.where(grid.x_of_node - 500.0 > 60.0, 28.0, 20.0)


def slope_flow(grid):
    """The Savage-Hutter component (defaults) with :func:`friction_map` on ``grid``."""
    return ShallowGranularFlow(
        grid, rheology="savage_hutter", basal_friction_angle=friction_map(grid)
    )


def slope_run(duration=DURATION, interval=INTERVAL, **recorder_kw):
    """Record a run of :func:`slope_flow` on :func:`slope_grid`; returns ``(flow, recorder)``."""
    flow = slope_flow(slope_grid())
    recorder = Recorder(flow, interval=interval, **recorder_kw)
    recorder.run(duration)
    return flow, recorder


@pytest.fixture(scope="module")
def run():
    grid = slope_grid()
    initial = {name: grid.at_node[name].copy() for name in grid.at_node}
    flow = slope_flow(grid)
    released = flow.total_volume
    recorder = Recorder(flow, interval=INTERVAL)
    recorder.run(DURATION)
    return {"flow": flow, "recorder": recorder, "initial": initial, "released": released}


@pytest.fixture(scope="module")
def written(run, tmp_path_factory):
    path = tmp_path_factory.mktemp("netcdf") / "run.nc"
    ds = run["recorder"].to_dataset()
    assert run["recorder"].to_netcdf(path) == str(path)
    return {"ds": ds, "path": path, "back": read_run(path)}


def test_frames_fall_exactly_on_the_output_times(run):
    times = run["recorder"].times
    assert times.tolist() == (np.arange(13) * INTERVAL).tolist()
    assert run["flow"].elapsed_time == DURATION


def test_chunked_runs_land_exactly_on_an_interval_that_is_not_binary():
    flow, recorder = slope_run(duration=0.3, interval=0.1)
    recorder.run(0.3)  # 0.3 + 0.3 is not 0.6 in floating point
    recorder.run(0.05, sample_end=True)
    expected = [k * 0.1 for k in range(7)] + [flow.elapsed_time]
    assert recorder.times.tolist() == expected
    assert flow.elapsed_time == 0.6000000000000001 + 0.05


def test_the_flow_moves_downslope_between_frames(written):
    depth = written["ds"]["depth"]
    centre = (depth * depth["x"]).sum(("y", "x")) / depth.sum(("y", "x"))
    assert np.all(np.diff(centre.values) > 0.0)


def test_round_trip_is_bit_identical(written):
    ds, back = written["ds"], written["back"]
    assert set(back.variables) == set(ds.variables)
    for name, variable in ds.variables.items():
        assert back[name].dims == variable.dims, name
        assert back[name].dtype == variable.dtype, name
        assert back[name].values.tobytes() == variable.values.tobytes(), name
    # The history is stamped to the second when each is made, and the file
    # was made after the dataset: a second may lie between them.
    for history in (ds.attrs["history"], back.attrs["history"]):
        assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ recorded with .*", history)
    xr.testing.assert_identical(back, ds.assign_attrs(history=back.attrs["history"]))


def test_layout_dimensions_and_coordinates(written, run):
    ds = written["back"]
    grid = run["flow"].grid
    assert dict(ds.sizes) == {"time": 13, "y": SHAPE[0], "x": SHAPE[1]}
    for name in ("depth", "x_velocity", "y_velocity"):
        assert ds[name].dims == ("time", "y", "x")
    for name in (*HAZARD_VARIABLES, "final_depth", "elevation", "node_status"):
        assert ds[name].dims == ("y", "x")
    assert np.array_equal(ds["x"], grid.x_of_node[: SHAPE[1]])
    assert np.array_equal(ds["y"], grid.y_of_node[:: SHAPE[1]])
    assert np.all(np.diff(ds["x"]) > 0.0) and np.all(np.diff(ds["y"]) > 0.0)
    assert ds["time"].attrs["units"] == "s"


def test_cf_attributes(written):
    ds = written["back"]
    assert ds.attrs["Conventions"] == "CF-1.8"
    expected_units = {
        "depth": "m", "x_velocity": "m/s", "y_velocity": "m/s", "elevation": "m",
        "max_depth": "m", "max_speed": "m/s", "max_pressure": "Pa",
        "max_momentum_flux": "m3/s2", "arrival_time": "s", "final_depth": "m",
        "x": "m", "y": "m", "time": "s",
    }  # fmt: skip
    for name, units in expected_units.items():
        assert ds[name].attrs["units"] == units, name
        assert ds[name].attrs["long_name"], name
    assert ds["elevation"].attrs["standard_name"] == "surface_altitude"
    assert ds["x"].attrs["standard_name"] == "projection_x_coordinate"
    assert ds["node_status"].attrs["flag_meanings"].split()[-1] == "closed"
    assert "crs" not in ds and "grid_mapping" not in ds["depth"].attrs


def test_version_volumes_and_time_are_global_attributes(written, run):
    attrs, flow = written["back"].attrs, run["flow"]
    assert attrs["landlab_granularflow_version"] == landlab_granularflow.__version__
    assert landlab_granularflow.__version__ in attrs["source"]
    assert attrs["elapsed_time"] == DURATION
    assert attrs["output_interval"] == INTERVAL
    assert attrs["released_volume"] == run["released"]
    assert attrs["final_volume"] == flow.total_volume
    assert attrs["outflow_volume"] == flow.volume_outflow
    assert attrs["released_volume"] > 200.0


def test_the_volumes_are_series_on_time(written, run):
    back, flow = written["back"], run["flow"]
    volume, outflow = back["volume"].values, back["outflow_volume"].values
    assert back["volume"].dims == ("time",) and back["volume"].attrs["units"] == "m3"
    assert back["outflow_volume"].attrs["long_name"].startswith("Volume that has left the grid")
    assert "entrained_volume" not in back and "entrained_volume" not in back.attrs
    assert volume[-1] == flow.total_volume and outflow[-1] == flow.volume_outflow
    assert volume[0] == run["released"] and outflow[0] == 0.0
    # What is on the grid plus what left is what was released, at every
    # frame, to round-off (the cosines of the depth field's conversion).
    assert np.all(np.diff(outflow) >= 0.0)
    np.testing.assert_allclose(volume + outflow, run["released"], rtol=1e-12, atol=0.0)
    assert back["elevation"].attrs["comment"].startswith("at the start of the recording")


def test_every_parameter_is_stored(written, run):
    parameters = run["flow"].parameters
    back = run_parameters(written["back"])
    assert set(back) == set(parameters)
    for key, value in parameters.items():
        if isinstance(value, np.ndarray):
            assert np.array_equal(back[key], value), key
        else:
            assert back[key] == value and type(back[key]) is type(value), key
    attrs = written["back"].attrs
    assert attrs["parameter_rheology"] == "savage_hutter"
    assert attrs["parameter_reference_slope"] == "None"
    assert attrs["parameter_centripetal_friction"] == "True"


def test_friction_maps_are_variables_not_attributes(written, run):
    ds = written["back"]
    for name in ("parameter_basal_friction_angle", "parameter_rheology_basal_friction_angle"):
        assert name not in ds.attrs
        assert ds[name].dims == ("y", "x")
        assert ds[name].attrs["units"] == "degree"
        assert np.array_equal(ds[name].values, friction_map(run["flow"].grid).reshape(SHAPE))


def test_scalar_parameters_have_their_declared_units(written):
    listed = dict(
        entry.split(": ") for entry in written["back"].attrs["attribute_units"].split("; ")
    )
    assert listed["parameter_rheology_internal_friction_angle"] == "degree"
    assert listed["parameter_rheology_strain_rate_scale"] == "s-1"
    assert listed["parameter_density"] == "kg m-3"
    assert listed["elapsed_time"] == "s"
    assert "parameter_rheology_switch" not in listed  # a name, not a quantity


def test_arrival_time_is_nan_where_never_reached(written, run):
    arrival = run["flow"].grid.at_node["granular_flow__arrival_time"].reshape(SHAPE)
    never = np.isnan(arrival)
    assert never.any() and (~never).any()
    back = written["back"]["arrival_time"].values
    assert np.array_equal(np.isnan(back), never)
    assert np.array_equal(back[~never], arrival[~never])
    with netCDF4.Dataset(written["path"]) as nc:
        variable = nc["arrival_time"]
        assert np.isnan(variable.getncattr("_FillValue"))
        assert np.ma.getmaskarray(variable[:]).sum() == never.sum()


def test_file_opens_with_netcdf4_compressed(written):
    with netCDF4.Dataset(written["path"]) as nc:
        assert nc.getncattr("Conventions") == "CF-1.8"
        assert nc.dimensions["time"].isunlimited()
        assert nc["depth"].dimensions == ("time", "y", "x")
        assert nc["depth"].getncattr("units") == "m"
        assert nc["depth"].filters()["zlib"] and nc["max_depth"].filters()["zlib"]
        assert "_FillValue" not in nc["depth"].ncattrs()
        assert np.array_equal(nc["time"][:], np.arange(13) * INTERVAL)


def test_dataset_to_grid_gives_back_the_component_fields(written, run):
    grid = run["flow"].grid
    back = dataset_to_grid(written["back"])
    assert back.shape == grid.shape and back.dx == grid.dx and back.dy == grid.dy
    assert np.array_equal(back.x_of_node, grid.x_of_node)
    assert np.array_equal(back.y_of_node, grid.y_of_node)
    assert np.array_equal(back.status_at_node, grid.status_at_node)
    assert set(back.at_node) == set(grid.at_node)
    for name in grid.at_node:
        assert back.at_node[name].tobytes() == grid.at_node[name].tobytes(), name
        assert back.at_node.units[name] == ShallowGranularFlow._info[name]["units"], name


def test_dataset_to_grid_at_an_earlier_frame(written, run):
    initial = run["initial"]["granular_flow__depth"]
    for time in (0, -13, 0.0):
        depth = dataset_to_grid(written["back"], time=time).at_node["granular_flow__depth"]
        assert np.array_equal(depth, initial)
    middle = dataset_to_grid(written["back"], time=1.5).at_node["granular_flow__depth"]
    assert np.array_equal(middle, written["back"]["depth"].sel(time=1.5).values.ravel())


@pytest.mark.parametrize(
    "time, message",
    [
        (13, "not a frame"),
        (0.3, "not a recorded time"),
        ("last", "integer frame"),
        (True, "integer frame"),
    ],
)
def test_dataset_to_grid_rejects_bad_times(written, time, message):
    with pytest.raises(ValueError, match=message):
        dataset_to_grid(written["back"], time=time)


def test_dataset_to_grid_needs_a_run_dataset():
    with pytest.raises(ValueError, match="grid_dx"):
        dataset_to_grid(xr.Dataset(coords={"x": [0.0], "y": [0.0]}))


def test_explicit_crs_adds_a_grid_mapping(tmp_path):
    pytest.importorskip("pyproj")
    flow, recorder = slope_run(duration=0.5, interval=0.5, crs="EPSG:32632")
    back = read_run(recorder.to_netcdf(tmp_path / "utm.nc"))
    assert back["crs"].attrs["grid_mapping_name"] == "transverse_mercator"
    assert "UTM zone 32N" in back["crs"].attrs["crs_wkt"]
    assert back["crs"].attrs["spatial_ref"] == back["crs"].attrs["crs_wkt"]
    for name in ("depth", "max_depth", "elevation", "parameter_basal_friction_angle"):
        assert back[name].attrs["grid_mapping"] == "crs", name


def test_crs_of_the_grid_is_found_and_restored(tmp_path):
    georeference = pytest.importorskip("landlab_granularflow.io.georeference")
    grid = slope_grid()
    georeference.set_crs(grid, "EPSG:2056")
    recorder = Recorder(ShallowGranularFlow(grid), interval=1.0)
    back = read_run(recorder.to_netcdf(tmp_path / "swiss.nc"))
    assert back["crs"].attrs["landlab_crs"] == "EPSG:2056"
    assert georeference.georeference_of(dataset_to_grid(back)).crs == "EPSG:2056"


def test_dem_reader_reads_the_elevation_back(written):
    dem = pytest.importorskip("landlab_granularflow.io.dem")
    grid = dem.read_dem(written["path"], variable="elevation")
    assert np.array_equal(
        grid.at_node["topographic__elevation"], written["ds"]["elevation"].values.ravel()
    )


def test_record_adds_frames_when_the_user_drives_the_component():
    grid = slope_grid()
    flow = ShallowGranularFlow(grid)
    recorder = Recorder(flow, interval=None, fields=["granular_flow__depth"])
    for _ in range(3):
        flow.run_one_step(0.2)
        recorder.record()
    grid.at_node["granular_flow__depth"][grid.core_nodes] += 0.1  # a driver adds material
    assert recorder.record() == flow.elapsed_time  # same time: the frame is replaced
    ds = recorder.to_dataset()
    assert ds["time"].values.tolist() == [0.0, 0.2, 0.4, 0.6000000000000001]
    assert list(ds.data_vars)[0] == "depth" and "x_velocity" not in ds
    assert np.array_equal(ds["depth"][-1].values.ravel(), grid.at_node["granular_flow__depth"])
    assert ds.attrs["output_interval"] == "None"


def test_outputs_passed_outside_the_recorder_are_reported():
    flow = ShallowGranularFlow(slope_grid())
    recorder = Recorder(flow, interval=0.1)
    flow.run_one_step(0.25)
    with pytest.warns(UserWarning, match="passed 2 output time"):
        recorder.run(0.05)
    assert recorder.times.tolist() == [0.0, 0.30000000000000004]


def test_write_run_rejects_a_bad_compression_level(written, tmp_path):
    with pytest.raises(ValueError, match="complevel"):
        write_run(written["ds"], tmp_path / "x.nc", complevel=0)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"interval": 0.0}, "interval must be a positive"),
        ({"interval": float("nan")}, "interval must be a positive"),
        ({"fields": ["granular_flow__speed"]}, "not a field at the grid's nodes"),
        ({"fields": ["granular_flow__max_depth"]}, "written once as a map"),
        ({"fields": ["granular_flow__depth", "granular_flow__depth"]}, "twice"),
        ({"fields": []}, "at least one"),
        ({"crs": "not a crs"}, "crs is not a coordinate reference system"),
    ],
)
def test_recorder_rejects_bad_settings(kwargs, message):
    if "crs" in kwargs:
        pytest.importorskip("pyproj")
    flow = ShallowGranularFlow(slope_grid())
    with pytest.raises(ValueError, match=message):
        Recorder(flow, **kwargs)


def test_recorder_rejects_what_is_not_a_component():
    with pytest.raises(ValueError, match="ShallowGranularFlow"):
        Recorder(slope_grid())


def test_run_rejects_a_negative_duration(run):
    with pytest.raises(ValueError, match="duration"):
        run["recorder"].run(-1.0)


def test_crs_without_pyproj_keeps_the_code(monkeypatch):
    monkeypatch.setitem(sys.modules, "pyproj", None)  # import pyproj now fails
    flow = ShallowGranularFlow(slope_grid())
    ds = Recorder(flow, crs="EPSG:2056").to_dataset()
    assert ds["crs"].attrs["epsg_code"] == "EPSG:2056"
    assert ds["depth"].attrs["grid_mapping"] == "crs"
    with pytest.raises(ValueError, match="WKT or 'EPSG:<code>' string"):
        Recorder(flow, crs=2056)
