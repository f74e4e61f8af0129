"""Path coordinates, profiles, runout, footprints and differences of hand-built runs."""

import json
import math

import numpy as np
import pyproj
import pytest
import shapefile
import xarray as xr

import landlab_granularflow.analysis  # noqa: F401  (registers ds.granularflow)
from landlab_granularflow.analysis import NoRunoutError
from landlab_granularflow.analysis import Polyline
from landlab_granularflow.analysis import compare_footprints
from landlab_granularflow.analysis import difference
from landlab_granularflow.analysis import path_coordinates
from landlab_granularflow.analysis import path_profile
from landlab_granularflow.analysis import read_path
from landlab_granularflow.analysis import runout
from landlab_granularflow.io import write_run

from .synthetic_runs import ORIGIN
from .synthetic_runs import plane
from .synthetic_runs import synthetic_run

SHAPE = (21, 41)  # 40 m x 80 m of 2 m cells
DX = 2.0
SLOPE = 30.0
X0, Y0 = ORIGIN


def node_xy(ds):
    return np.meshgrid(ds["x"].values, ds["y"].values)


def at(rows, cols, value, base=0.0):
    """A map of SHAPE that is ``value`` on rows x cols (slices) and ``base`` elsewhere."""
    values = np.full(SHAPE, base)
    values[rows, cols] = value
    return values


def fall_line(y=20.0):
    """A path down the plane, along x at ``y`` m above the lower-left node, 80 m long."""
    return [(X0, Y0 + y), (X0 + 80.0, Y0 + y)]


@pytest.fixture
def release():
    return at(slice(8, 13), slice(3, 6), True, base=False)  # x = 6..10 m, y = 16..24 m


@pytest.fixture
def run(release):
    pressure = at(slice(8, 13), slice(3, 26), 5000.0, base=200.0)
    pressure[13, 30] = 1500.0  # the farthest node above 1 kPa: x = 60 m, 6 m off the path
    return synthetic_run(
        plane(SHAPE, DX, SLOPE),
        release=release,
        max_pressure=pressure,
        max_depth=at(slice(8, 13), slice(3, 21), 0.5, base=0.05),  # 0.1 m reached to x = 40 m
        max_speed=at(slice(8, 13), slice(3, 16), 2.0, base=0.5),  # 1 m/s reached to x = 30 m
    )


# -- path coordinates ----------------------------------------------------------


def test_straight_path_s_and_l_are_distances_along_and_across_the_line(run):
    start, end = np.array([X0 + 4.0, Y0 + 6.0]), np.array([X0 + 76.0, Y0 + 34.0])
    unit = (end - start) / np.linalg.norm(end - start)
    x, y = node_xy(run)
    along = (x - start[0]) * unit[0] + (y - start[1]) * unit[1]
    across = unit[0] * (y - start[1]) - unit[1] * (x - start[0])
    coordinates = path_coordinates(run, [start, end])
    # Every node, also those beyond the ends (on the extended line).
    np.testing.assert_allclose(coordinates["s"].values, along, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(coordinates["l"].values, across, rtol=0.0, atol=1e-9)
    assert coordinates.attrs["path_length"] == pytest.approx(math.hypot(72.0, 28.0), abs=1e-12)
    middle = start + 0.37 * (end - start)  # a vertex on the line changes nothing
    three = path_coordinates(run, [start, middle, end])
    np.testing.assert_allclose(three["s"].values, along, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(three["l"].values, across, rtol=0.0, atol=1e-9)


def test_circular_arc_s_is_radius_times_angle():
    shape, radius = (41, 41), 60.0
    ds = synthetic_run(np.zeros(shape), spacing=DX)
    angles = np.radians(np.linspace(0.0, 90.0, 721))  # centre at the lower-left node
    arc = np.column_stack((X0 + radius * np.cos(angles), Y0 + radius * np.sin(angles)))
    coordinates = path_coordinates(ds, arc)
    x, y = node_xy(ds)
    r = np.hypot(x - X0, y - Y0)
    theta = np.arctan2(y - Y0, x - X0)
    on_arc = (np.abs(r - radius) < 0.5 * DX) & (theta >= 0.0) & (theta <= np.pi / 2)
    assert np.count_nonzero(on_arc) > 40
    s, l_coordinate = coordinates["s"].values[on_arc], coordinates["l"].values[on_arc]
    assert np.max(np.abs(s - radius * theta[on_arc])) < 0.5 * DX
    # Counter-clockwise: the centre lies to the left, so l = R - r (the chords are 0.4 mm short).
    np.testing.assert_allclose(l_coordinate, radius - r[on_arc], rtol=0.0, atol=1e-3)


def test_vertex_sides_follow_the_bend():
    path = Polyline([(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)])  # east, then a left turn north
    s, l_coordinate = path.coordinates_of([11.0, 9.0, 10.0], [-1.0, 1.0, -3.0])
    # (9, 1) is 1 m from both segments: the one nearer the start takes it.
    assert s.tolist() == [10.0, 9.0, 10.0]
    # Outside the bend (south-east of the corner): right; inside: left.
    np.testing.assert_allclose(l_coordinate, [-math.sqrt(2.0), 1.0, -3.0], rtol=0, atol=1e-12)


# -- profile -------------------------------------------------------------------


def test_profile_along_the_fall_line(run):
    rows, cols = np.meshgrid(np.arange(SHAPE[0]), np.arange(SHAPE[1]), indexing="ij")
    run["max_momentum_flux"].values[...] = 0.1 * cols + 0.01 * rows
    profile = path_profile(run, fall_line())
    assert profile.sizes["s"] == SHAPE[1]
    np.testing.assert_array_equal(profile["s"].values, DX * np.arange(SHAPE[1]))
    np.testing.assert_array_equal(profile["nodes"].values, SHAPE[0])
    # The largest over every row: that of the last row.
    np.testing.assert_allclose(
        profile["max_momentum_flux"].values, 0.1 * cols[0] + 0.2, rtol=0.0, atol=1e-12
    )
    expected_bed = 1000.0 - math.tan(math.radians(SLOPE)) * profile["s"].values
    np.testing.assert_allclose(profile["elevation"].values, expected_bed, rtol=0.0, atol=1e-9)
    assert profile["release"].values.nonzero()[0].tolist() == [3, 4, 5]
    np.testing.assert_array_equal(profile["release_depth"].values[3:6], 1.0)
    assert (
        profile["max_pressure"].values[25] == 5000.0
        and profile["max_pressure"].values[30] == 1500.0
    )
    assert np.isnan(profile["arrival_time"].values[10]) and profile["arrival_time"].values[4] == 0.0
    assert profile["max_depth"].attrs["units"] == "m"
    narrow = path_profile(run, fall_line(), width=8.0)  # |l| <= 4 m: y = 16..24 m, 5 rows
    np.testing.assert_array_equal(narrow["nodes"].values, 5)
    np.testing.assert_allclose(
        narrow["max_momentum_flux"].values, 0.1 * cols[0] + 0.12, rtol=0.0, atol=1e-12
    )
    assert narrow["max_pressure"].values[30] == 200.0  # the node 6 m off the path is left out
    coarse = path_profile(run, fall_line(), spacing=5.0)
    np.testing.assert_array_equal(coarse["s"].values, 5.0 * np.arange(17))


# -- runout --------------------------------------------------------------------


def test_runout_point_and_angle_on_the_fall_line(run):
    point = runout(run, fall_line())
    assert (point.s, point.x, point.y) == (60.0, X0 + 60.0, Y0 + 26.0)
    assert (point.top_s, point.top_x) == (6.0, X0 + 6.0)
    assert point.travel_distance == 54.0
    assert point.drop_height == pytest.approx(54.0 * math.tan(math.radians(SLOPE)), abs=1e-9)
    assert point.runout_angle == pytest.approx(SLOPE, abs=1e-9)
    assert (point.threshold, point.units) == (1000.0, "Pa")
    # Depth (0.1 m) and speed (1 m/s) thresholds, and a narrower domain.
    assert runout(run, fall_line(), variable="max_depth").s == 40.0
    assert runout(run, fall_line(), variable="max_speed").s == 30.0
    assert runout(run, fall_line(), variable="max_speed", threshold=0.4).s == 80.0
    assert runout(run, fall_line(), width=8.0).s == 50.0
    with pytest.raises(NoRunoutError, match="no node beside the path has max_pressure above 1e"):
        runout(run, fall_line(), threshold=1e6)
    with pytest.raises(ValueError, match="give a threshold for 'max_momentum_flux'"):
        runout(run, fall_line(), variable="max_momentum_flux")


def test_runout_angle_on_a_path_across_the_slope():
    # A path at azimuth phi from the fall line, tan(phi) = 1/2: the runout angle is
    # arctan(tan(slope) cos(phi)), with cos(phi) = 2 / sqrt(5).
    release = at(2, 4, True, base=False)  # x = 8 m, y = 4 m: on the path
    depth = at(16, 32, 0.5)  # x = 64 m, y = 32 m: on the path
    ds = synthetic_run(plane(SHAPE, DX, SLOPE), release=release, max_depth=depth)
    point = runout(ds, [(X0, Y0), (X0 + 80.0, Y0 + 40.0)], variable="max_depth")
    assert (point.x, point.y) == (X0 + 64.0, Y0 + 32.0)
    assert point.travel_distance == pytest.approx(28.0 * math.sqrt(5.0), abs=1e-9)
    expected = math.atan(math.tan(math.radians(SLOPE)) * 2.0 / math.sqrt(5.0))
    assert point.runout_angle == pytest.approx(math.degrees(expected), abs=1e-9)


def test_runout_needs_a_release():
    ds = synthetic_run(plane(SHAPE, DX, SLOPE), max_depth=at(5, 5, 1.0))
    with pytest.raises(ValueError, match="no release"):
        runout(ds, fall_line(), variable="max_depth")


# -- paths: files, CRS, grid ---------------------------------------------------


def geojson_line(coordinates, crs=None):
    line = {
        "type": "Feature",
        "properties": {"name": "path"},
        "geometry": {"type": "LineString", "coordinates": [list(c) for c in coordinates]},
    }
    collection = {"type": "FeatureCollection", "features": [line]}
    if crs is not None:
        collection["crs"] = {"type": "name", "properties": {"name": crs}}
    return collection


def write_line_shapefile(folder, coordinates, crs):
    files = {part: open(folder / f"path.{part}", "wb") for part in ("shp", "shx", "dbf")}
    # File objects: pyshp 3.1 leaves a file open when it is given a path to write.
    with shapefile.Writer(**files, shapeType=shapefile.POLYLINE) as shp:
        shp.field("name", "C")
        shp.line([[list(c) for c in coordinates]])
        shp.record("path")
    for stream in files.values():
        stream.close()
    (folder / "path.prj").write_text(pyproj.CRS(crs).to_wkt("WKT1_ESRI"))
    return folder / "path.shp"


def test_path_files_and_their_crs(run, tmp_path):
    expected = runout(run, fall_line())
    same = tmp_path / "same.geojson"
    same.write_text(json.dumps(geojson_line(fall_line(), "urn:ogc:def:crs:EPSG::2056")))
    assert read_path(same).crs == "EPSG:2056"
    assert runout(run, same) == expected
    shp = write_line_shapefile(tmp_path, fall_line(), "EPSG:2056")
    assert runout(run, shp) == expected
    multi = {"type": "MultiLineString", "coordinates": [fall_line()]}  # as QGIS exports lines
    assert runout(run, multi) == expected
    # The same line in LV03 is reprojected onto the run's LV95, with a warning.
    to_lv03 = pyproj.Transformer.from_crs("EPSG:2056", "EPSG:21781", always_xy=True).transform
    lv03_line = [to_lv03(x, y) for x, y in fall_line()]
    other = tmp_path / "other.geojson"
    other.write_text(json.dumps(geojson_line(lv03_line, "urn:ogc:def:crs:EPSG::21781")))
    with pytest.warns(UserWarning, match="the path is in the CRS EPSG:21781, the run in "
                                         "EPSG:2056: reprojected to the run's CRS"):  # fmt: skip
        profile = path_profile(run, other)
    assert profile.sizes == path_profile(run, fall_line()).sizes
    (tmp_path / "lv03").mkdir()
    shp_lv03 = write_line_shapefile(tmp_path / "lv03", lv03_line, "EPSG:21781")
    with pytest.warns(UserWarning, match="the path is in the CRS 'CH1903_LV03'"):
        assert runout(run, shp_lv03) == expected
    # Given in LV03 coordinates but labelled LV95, it lies off the run.
    (tmp_path / "mislabelled").mkdir()
    wrong = write_line_shapefile(tmp_path / "mislabelled", lv03_line, "EPSG:2056")
    with pytest.raises(ValueError, match="the path leaves the grid"):
        runout(run, wrong)


def test_path_off_the_grid_and_bad_paths(run):
    # 1 m beyond the last node is still on its cell; 2 m is not.
    assert path_profile(run, [(X0, Y0 + 20.0), (X0 + 81.0, Y0 + 20.0)]).sizes["s"] == 41
    with pytest.raises(ValueError, match=r"the path leaves the grid: its vertex \(2600082, "):
        path_profile(run, [(X0, Y0 + 20.0), (X0 + 82.0, Y0 + 20.0)])
    with pytest.raises(ValueError, match="reference system"):
        runout(run, [(0.0, 0.0), (80.0, 0.0)])  # local coordinates, not LV95
    with pytest.raises(ValueError, match="at least two distinct vertices"):
        read_path([(X0, Y0), (X0, Y0)])
    with pytest.raises(ValueError, match="one GeoJSON LineString .found LineString, LineString"):
        read_path({"type": "FeatureCollection", "features": [geojson_line(fall_line())] * 2})


def test_not_a_run(tmp_path):
    text = tmp_path / "notes.nc"
    text.write_text("not a NetCDF file")
    with pytest.raises(ValueError, match="'.*notes.nc' is not the NetCDF file of a run"):
        runout(text, fall_line())
    dem = tmp_path / "dem.nc"
    xr.Dataset({"z": (("y", "x"), np.zeros((2, 2)))}).to_netcdf(dem)
    with pytest.raises(ValueError, match="dem.nc' is not a ShallowGranularFlow run: it has no x"):
        path_profile(dem, fall_line())
    with pytest.raises(ValueError, match="run file not found"):
        path_profile(tmp_path / "missing.nc", fall_line())


def test_a_run_file_gives_the_dataset_results(run, tmp_path):
    path = write_run(run, tmp_path / "run.nc")
    assert runout(path, fall_line()) == runout(run, fall_line())


# -- footprints ----------------------------------------------------------------


@pytest.fixture
def two_runs():
    bed = plane(SHAPE, DX, SLOPE)
    a = synthetic_run(bed, max_depth=at(slice(5, 10), slice(5, 15), 0.5, base=0.05))  # 50 nodes
    b = synthetic_run(bed, max_depth=at(slice(7, 12), slice(8, 20), 0.3))  # 60 nodes
    return a, b


def assert_counts(result, both, assessed, reference, runouts):
    """Areas of a comparison from node counts (cells of 4 m2), and its runouts along x, m."""
    assert result.true_positive_area == both * 4.0
    assert result.false_positive_area == (assessed - both) * 4.0
    assert result.false_negative_area == (reference - both) * 4.0
    union = assessed + reference - both
    assert result.intersection_over_union == pytest.approx(both / union, rel=1e-15)
    assert (result.runout_a, result.runout_b, result.runout_difference) == runouts


def test_compare_two_runs(two_runs):
    a, b = two_runs
    result = compare_footprints(a, b, path=fall_line())
    # Overlap: rows 7..9 x columns 8..14 = 21 nodes.
    assert_counts(result, 21, 60, 50, (28.0, 38.0, 10.0))
    counts = np.bincount(result.categories.values.ravel(), minlength=4)
    assert counts.tolist() == [SHAPE[0] * SHAPE[1] - 89, 21, 39, 29]
    lower = compare_footprints(a, b, threshold=0.01)  # a covers the whole grid
    assert lower.false_negative_area == (SHAPE[0] * SHAPE[1] - 60) * 4.0
    assert np.isnan(compare_footprints(a, b).runout_difference)  # no path, no runouts


def test_compare_a_run_with_an_observed_polygon(two_runs, tmp_path):
    _, b = two_runs
    # Nodes x = 10..30 m (columns 5..15) and y = 10..18 m (rows 5..9): 55 nodes.
    ring = [(X0 + 9.0, Y0 + 9.0), (X0 + 31.0, Y0 + 9.0), (X0 + 31.0, Y0 + 19.0),
            (X0 + 9.0, Y0 + 19.0), (X0 + 9.0, Y0 + 9.0)]  # fmt: skip
    observed = {"type": "FeatureCollection",
                "crs": {"type": "name", "properties": {"name": "EPSG:2056"}},
                "features": [{"type": "Feature", "properties": {},
                              "geometry": {"type": "Polygon", "coordinates": [ring]}}]}  # fmt: skip
    file = tmp_path / "event.geojson"
    file.write_text(json.dumps(observed))
    for polygon in (file, ring):
        result = compare_footprints(polygon, b, path=fall_line())
        # Overlap: rows 7..9 x columns 8..15 = 24 nodes.
        assert_counts(result, 24, 60, 55, (30.0, 38.0, 8.0))
    # The same polygon in LV03 is reprojected onto the run's LV95.
    to_lv03 = pyproj.Transformer.from_crs("EPSG:2056", "EPSG:21781", always_xy=True).transform
    observed["crs"]["properties"]["name"] = "EPSG:21781"
    geometry = observed["features"][0]["geometry"]
    geometry["coordinates"] = [[list(to_lv03(x, y)) for x, y in ring]]
    with pytest.warns(UserWarning, match="polygon a is in the CRS EPSG:21781, the run in"):
        assert_counts(compare_footprints(observed, b, path=fall_line()), 24, 60, 55,
                      (30.0, 38.0, 8.0))  # fmt: skip
    with pytest.raises(ValueError, match="polygon b contains no node of the grid"):
        compare_footprints(b, [(0.0, 0.0), (5.0, 0.0), (5.0, 5.0)])
    with pytest.raises(ValueError, match="at least one run"):
        compare_footprints(ring, file)


def test_difference_of_two_runs(two_runs):
    a, b = two_runs
    diff = difference(a, b)
    np.testing.assert_array_equal(
        diff["max_depth"].values, b["max_depth"].values - a["max_depth"].values
    )
    assert diff["max_depth"].values[8, 10] == pytest.approx(-0.2, abs=1e-15)
    assert diff["max_depth"].attrs["units"] == "m"
    assert diff["max_depth"].attrs["long_name"].startswith("Difference (b - a) in peak")
    assert diff["crs"].attrs["landlab_crs"] == "EPSG:2056"
    coarse = synthetic_run(np.zeros((11, 21)), spacing=4.0)
    with pytest.raises(
        ValueError, match="run a and run b are on different grids: run a has 21 x 41"
    ):
        difference(a, coarse)
    elsewhere = synthetic_run(plane(SHAPE, DX, SLOPE), crs="EPSG:21781")
    with pytest.raises(
        ValueError, match="CRS mismatch: run a is in EPSG:2056, run b in EPSG:21781"
    ):
        difference(a, elsewhere)
    with pytest.raises(ValueError, match="different grids"):
        compare_footprints(a, coarse)


def test_accessor_gives_the_functions_results(run, two_runs):
    a, b = two_runs
    assert run.granularflow.runout(fall_line()) == runout(run, fall_line())
    assert run.granularflow.path_profile(fall_line()).equals(path_profile(run, fall_line()))
    xr.testing.assert_identical(a.granularflow.difference(b), difference(a, b))
    assert a.granularflow.compare_footprints(b).true_positive_area == 21 * 4.0
