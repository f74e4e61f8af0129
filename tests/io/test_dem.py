"""Reading DEMs: ESRI ASCII, GeoTIFF and NetCDF round trips, row order, NoData, CRS."""

import copy
import sys

import numpy as np
import pytest
import xarray as xr
from landlab import NodeStatus
from landlab import RasterModelGrid
from landlab.io import esri_ascii

from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.io import CRS_FIELD
from landlab_granularflow.io import Raster
from landlab_granularflow.io import georeference_of
from landlab_granularflow.io import read_dem
from landlab_granularflow.io import read_raster
from landlab_granularflow.io import set_crs

try:
    import rasterio
    from rasterio.transform import Affine
except ImportError:  # the geotiff extra is not installed
    rasterio = None

needs_rasterio = pytest.mark.skipif(rasterio is None, reason="GeoTIFF needs the geotiff extra")

N_ROWS, N_COLS = 5, 7
WEST, SOUTH = 600_000.0, 5_100_000.0  # outer corner of the south-west pixel, m
#: NoData cells as (row from the north, column), the way the files list them.
NODATA_CELLS = [(0, 6), (3, 2)]
UTM32 = "EPSG:32632"
#: The WKT of a projected CRS, as a .prj file or a CF grid mapping carries it.
UTM32_WKT = (
    'PROJCS["WGS 84 / UTM zone 32N",GEOGCS["WGS 84",DATUM["WGS_1984",'
    'SPHEROID["WGS 84",6378137,298.257223563]],PRIMEM["Greenwich",0],'
    'UNIT["degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],'
    'PARAMETER["latitude_of_origin",0],PARAMETER["central_meridian",9],'
    'PARAMETER["scale_factor",0.9996],PARAMETER["false_easting",500000],'
    'PARAMETER["false_northing",0],UNIT["metre",1],AUTHORITY["EPSG","32632"]]'
)


def elevation(x, y):
    """An asymmetric surface: every node has its own value, rising north and east."""
    return 500.0 + 0.3 * (x - WEST) + 2.0 * (y - SOUTH) + 0.01 * (x - WEST) * (y - SOUTH)


def top_first(dx, dy):
    """Pixel-centre elevations, northern row first, NoData cells set to NaN."""
    x = WEST + dx * (np.arange(N_COLS) + 0.5)
    y = SOUTH + dy * (np.arange(N_ROWS)[::-1] + 0.5)
    z = elevation(*np.meshgrid(x, y))
    for cell in NODATA_CELLS:
        z[cell] = np.nan
    return z


def assert_dem(grid, dx, dy, crs):
    """The grid holds the asymmetric DEM: geometry, values, open NoData nodes, CRS."""
    assert grid.shape == (N_ROWS, N_COLS)
    assert (grid.dx, grid.dy) == pytest.approx((dx, dy), rel=1e-12)
    assert tuple(grid.xy_of_lower_left) == pytest.approx(
        (WEST + 0.5 * dx, SOUTH + 0.5 * dy), rel=0, abs=1e-6
    )
    z = grid.at_node["topographic__elevation"]
    nodata = np.zeros((N_ROWS, N_COLS), dtype=bool)
    for row, col in NODATA_CELLS:
        nodata[N_ROWS - 1 - row, col] = True
    nodata = nodata.ravel()
    expected = elevation(grid.x_of_node, grid.y_of_node)
    np.testing.assert_allclose(z[~nodata], expected[~nodata], rtol=0, atol=1e-9)
    # Node 0 is the south-west pixel, the lowest value; the north-east corner is NoData.
    assert z[0] == pytest.approx(elevation(WEST + 0.5 * dx, SOUTH + 0.5 * dy), abs=1e-9)
    assert np.all(grid.status_at_node[nodata] == NodeStatus.FIXED_VALUE)
    assert not np.any(grid.status_at_node == NodeStatus.CLOSED)
    # The surface is linear along rows and columns: the filled cells continue it exactly.
    np.testing.assert_allclose(z[nodata], expected[nodata], rtol=0, atol=1e-9)
    assert georeference_of(grid).crs == crs


def write_esri_ascii(path, dx, corner=True, nodata=-9999.0, dy=None):
    """The asymmetric DEM as ESRI ASCII; with ``dy``, GDAL's ``dx``/``dy`` header."""
    dy_ = dx if dy is None else dy
    z = np.where(np.isnan(top_first(dx, dy_)), nodata, top_first(dx, dy_))
    ref = ("XLLCORNER", "YLLCORNER") if corner else ("XLLCENTER", "YLLCENTER")
    shift = (0.0, 0.0) if corner else (0.5 * dx, 0.5 * dy_)
    cells = f"CELLSIZE {dx!r}\n" if dy is None else f"dx {dx!r}\ndy {dy!r}\n"
    header = (
        f"NCOLS {N_COLS}\nNROWS {N_ROWS}\n{ref[0]} {WEST + shift[0]!r}\n"
        f"{ref[1]} {SOUTH + shift[1]!r}\n{cells}NODATA_VALUE {nodata!r}\n"
    )
    rows = "\n".join(" ".join(repr(float(v)) for v in row) for row in z)
    path.write_text(header + rows + "\n")
    return path


def write_geotiff(path, dx, dy, south_up=False, crs=UTM32, nodata=-9999.0, dtype="float32"):
    z = top_first(dx, dy)
    if south_up:
        z = z[::-1]
        transform = Affine(dx, 0.0, WEST, 0.0, dy, SOUTH)
    else:
        transform = Affine(dx, 0.0, WEST, 0.0, -dy, SOUTH + N_ROWS * dy)
    profile = dict(
        driver="GTiff", height=N_ROWS, width=N_COLS, count=1, dtype=dtype,
        crs=crs, transform=transform, nodata=nodata,
    )  # fmt: skip
    with rasterio.open(path, "w", **profile) as dst:
        dst.write(np.where(np.isnan(z), nodata, z).astype(dtype), 1)
    return path


def netcdf_dataset(dx, dy, descending_y=True):
    z = top_first(dx, dy)
    x = WEST + dx * (np.arange(N_COLS) + 0.5)
    y = SOUTH + dy * (np.arange(N_ROWS)[::-1] + 0.5)
    if not descending_y:
        z, y = z[::-1], y[::-1]
    return xr.Dataset(
        {
            "elevation": (("y", "x"), z, {"units": "m", "grid_mapping": "crs"}),
            "crs": ((), np.int32(0), {"crs_wkt": UTM32_WKT, "spatial_ref": UTM32_WKT}),
        },
        coords={"x": ("x", x, {"units": "m"}), "y": ("y", y, {"units": "m"})},
    )


# -- ESRI ASCII ----------------------------------------------------------------


@pytest.mark.parametrize("corner", [True, False])
def test_esri_ascii_orientation_origin_and_nodata(tmp_path, corner):
    path = write_esri_ascii(tmp_path / "dem.asc", 10.0, corner=corner)
    assert_dem(read_dem(path), 10.0, 10.0, None)


def test_esri_ascii_prj_gives_crs(tmp_path):
    path = write_esri_ascii(tmp_path / "dem.asc", 10.0)
    path.with_suffix(".prj").write_text(UTM32_WKT + "\n")
    assert_dem(read_dem(path), 10.0, 10.0, UTM32_WKT)


def test_esri_ascii_nan_cells_are_nodata_too(tmp_path):
    path = write_esri_ascii(tmp_path / "dem.asc", 10.0, nodata=float("nan"))
    assert_dem(read_dem(path), 10.0, 10.0, None)


def test_esri_ascii_round_trip_through_landlab_dump(tmp_path):
    grid = RasterModelGrid((4, 6), xy_spacing=3.0, xy_of_lower_left=(10.0, 20.0))
    z = grid.add_field("topographic__elevation", elevation(grid.x_of_node, grid.y_of_node))
    (tmp_path / "dump.asc").write_text(esri_ascii.dump(grid, name="topographic__elevation"))
    back = read_dem(tmp_path / "dump.asc")
    assert back.shape == grid.shape and back.dx == 3.0
    assert tuple(back.xy_of_lower_left) == (10.0, 20.0)
    np.testing.assert_allclose(back.at_node["topographic__elevation"], z, rtol=1e-12)
    assert not np.any(back.status_at_node == NodeStatus.CLOSED)


def test_extra_nodata_value_and_walls(tmp_path):
    path = write_esri_ascii(tmp_path / "dem.asc", 10.0)
    z_south_west = elevation(WEST + 5.0, SOUTH + 5.0)
    grid = read_dem(path, nodata_value=z_south_west, nodata="wall")
    assert grid.status_at_node[0] == NodeStatus.CLOSED
    assert np.count_nonzero(grid.status_at_node == NodeStatus.CLOSED) == len(NODATA_CELLS) + 1
    # The walls' elevations continue the terrain as the open nodes' do.
    np.testing.assert_allclose(
        grid.at_node["topographic__elevation"],
        read_dem(path, nodata_value=z_south_west).at_node["topographic__elevation"],
        rtol=0,
        atol=0,
    )


@pytest.mark.parametrize("nodata", ["closed", -9999.0, None])
def test_nodata_must_be_open_or_wall(tmp_path, nodata):
    path = write_esri_ascii(tmp_path / "dem.asc", 10.0)
    message = rf"nodata must be one of \['open', 'wall'\] \(got {nodata!r}\); .* nodata_value"
    with pytest.raises(ValueError, match=message):
        read_dem(path, nodata=nodata)


def test_format_from_suffix_or_fmt(tmp_path):
    path = write_esri_ascii(tmp_path / "dem.txt", 10.0)
    with pytest.raises(ValueError, match="cannot tell the format of .*dem.txt.*fmt="):
        read_dem(path)
    assert_dem(read_dem(path, fmt="esri_ascii"), 10.0, 10.0, None)
    with pytest.raises(ValueError, match="fmt must be one of"):
        read_dem(path, fmt="arcinfo")
    with pytest.raises(ValueError, match="raster file not found"):
        read_dem(tmp_path / "missing.asc")


def test_all_nodata_is_an_error(tmp_path):
    (tmp_path / "empty.asc").write_text(
        "NCOLS 3\nNROWS 2\nXLLCORNER 0\nYLLCORNER 0\nCELLSIZE 1\nNODATA_VALUE -9999\n"
        "-9999 -9999 -9999\n-9999 -9999 -9999\n"
    )
    with pytest.raises(ValueError, match="holds no valid cell"):
        read_dem(tmp_path / "empty.asc")


@pytest.mark.parametrize("corner", [True, False])
def test_esri_ascii_of_cells_that_are_not_square(tmp_path, corner):
    # GDAL writes dx and dy instead of cellsize when they differ.
    path = write_esri_ascii(tmp_path / "dem.asc", 4.0, corner=corner, dy=2.5)
    grid = read_dem(path)
    assert_dem(grid, 4.0, 2.5, None)
    # The same cells given as dx = dy read as a cellsize does.
    square = read_dem(write_esri_ascii(tmp_path / "square.asc", 4.0, corner=corner, dy=4.0))
    assert_dem(square, 4.0, 4.0, None)
    depth = grid.add_zeros("granular_flow__depth", at="node")
    depth[grid.core_nodes[:3]] = 1.0
    flow = ShallowGranularFlow(grid, rheology="hydraulic", basal_friction_angle=20.0)
    released = flow.total_volume
    flow.run_one_step(1.0)  # the solver takes dx != dy
    assert flow.substeps > 0 and released > 3 * 4.0 * 2.5
    assert flow.total_volume + flow.volume_outflow == pytest.approx(released, rel=1e-12)


def test_broken_esri_ascii_names_the_file(tmp_path):
    (tmp_path / "bad.asc").write_text("NCOLS 3\nNROWS 2\nCELLSIZE 1\n1 2 3\n")
    with pytest.raises(ValueError, match="bad.asc.* is not a valid ESRI ASCII grid"):
        read_dem(tmp_path / "bad.asc")


# -- GeoTIFF -------------------------------------------------------------------


@needs_rasterio
@pytest.mark.parametrize("south_up", [False, True])
def test_geotiff_orientation_nodata_and_crs(tmp_path, south_up):
    path = write_geotiff(tmp_path / "dem.tif", 10.0, 10.0, south_up=south_up, dtype="float64")
    assert_dem(read_dem(path), 10.0, 10.0, UTM32)


@needs_rasterio
def test_geotiff_rectangular_pixels_float32(tmp_path):
    path = write_geotiff(tmp_path / "dem.tif", 4.0, 2.5)
    grid = read_dem(path)
    assert (grid.dx, grid.dy) == (4.0, 2.5)
    z = grid.at_node["topographic__elevation"]
    expected = elevation(grid.x_of_node, grid.y_of_node)
    # float32 storage: about 7 significant digits of ~500 m; the filled cells continue it.
    np.testing.assert_allclose(z, expected, rtol=0, atol=1e-3)
    assert np.count_nonzero(grid.status_at_node == NodeStatus.CORE) == 3 * 5 - 1


@needs_rasterio
def test_geotiff_band_and_rotation_errors(tmp_path):
    path = write_geotiff(tmp_path / "dem.tif", 10.0, 10.0)
    with pytest.raises(ValueError, match=r"band must be in 1\.\.1"):
        read_dem(path, band=2)
    rotated = tmp_path / "rotated.tif"
    with rasterio.open(
        rotated, "w", driver="GTiff", height=3, width=3, count=1, dtype="float64",
        transform=Affine(10.0, 1.0, WEST, 1.0, -10.0, SOUTH),
    ) as dst:  # fmt: skip
        dst.write(np.ones((1, 3, 3)))
    with pytest.raises(ValueError, match="rotated or sheared"):
        read_dem(rotated)


@needs_rasterio
def test_geotiff_without_rasterio_names_the_extra(tmp_path, monkeypatch):
    path = write_geotiff(tmp_path / "dem.tif", 10.0, 10.0)
    monkeypatch.setitem(sys.modules, "rasterio", None)
    with pytest.raises(ImportError, match=r'pip install "landlab-granularflow\[geotiff\]"'):
        read_dem(path)


@needs_rasterio
def test_geographic_crs_warns(tmp_path):
    path = write_geotiff(tmp_path / "lonlat.tif", 0.001, 0.001, crs="EPSG:4326")
    with pytest.warns(UserWarning, match="geographic CRS"):
        grid = read_dem(path)
    assert georeference_of(grid).is_geographic


# -- NetCDF --------------------------------------------------------------------


@pytest.mark.parametrize("descending_y", [True, False])
def test_netcdf_orientation_nodata_and_crs(tmp_path, descending_y):
    path = tmp_path / "dem.nc"
    ds = netcdf_dataset(4.0, 2.0, descending_y=descending_y)
    ds.to_netcdf(path, encoding={"elevation": {"_FillValue": -9999.0}})
    with xr.open_dataset(path, mask_and_scale=False) as raw:  # NoData is in the file
        assert np.count_nonzero(raw["elevation"].values == -9999.0) == len(NODATA_CELLS)
    assert_dem(read_dem(path), 4.0, 2.0, UTM32_WKT)


def test_netcdf_variable_choice(tmp_path):
    path = tmp_path / "two.nc"
    ds = netcdf_dataset(4.0, 4.0)
    ds["slope"] = ds["elevation"] * 0.0 + 0.1
    ds.to_netcdf(path)
    with pytest.raises(ValueError, match=r"2 two-dimensional variables.*variable="):
        read_dem(path)
    assert_dem(read_dem(path, variable="elevation"), 4.0, 4.0, UTM32_WKT)
    with pytest.raises(ValueError, match="variable 'z' is not in"):
        read_dem(path, variable="z")


def test_netcdf_single_time_frame_and_epsg_code(tmp_path):
    path = tmp_path / "frame.nc"
    ds = netcdf_dataset(4.0, 4.0).expand_dims(time=[0.0])
    ds["crs"] = ((), np.int32(0), {"epsg_code": "EPSG:32632"})
    ds.to_netcdf(path)
    assert_dem(read_dem(path), 4.0, 4.0, UTM32)


def test_netcdf_needs_regular_coordinates(tmp_path):
    ds = netcdf_dataset(4.0, 4.0)
    x = ds["x"].values.copy()
    x[-1] += 1.0
    ds.assign_coords(x=x).to_netcdf(tmp_path / "uneven.nc")
    with pytest.raises(ValueError, match="x coordinates are not evenly spaced"):
        read_dem(tmp_path / "uneven.nc")
    xr.Dataset({"z": (("y", "x"), np.ones((3, 4)))}).to_netcdf(tmp_path / "bare.nc")
    with pytest.raises(ValueError, match="no coordinate values"):
        read_dem(tmp_path / "bare.nc")


# -- georeference --------------------------------------------------------------


def test_crs_travels_with_the_grid(tmp_path):
    netcdf_dataset(4.0, 4.0).to_netcdf(tmp_path / "dem.nc")
    grid = read_dem(tmp_path / "dem.nc")
    assert str(grid.at_grid[CRS_FIELD]) == UTM32_WKT
    assert georeference_of(copy.deepcopy(grid)).crs == UTM32_WKT
    assert str(grid.as_dataset()[f"at_grid:{CRS_FIELD}"].values) == UTM32_WKT
    set_crs(grid, None)
    assert georeference_of(grid).crs is None
    with pytest.raises(ValueError, match="crs must be a non-empty"):
        set_crs(grid, 32632)


@needs_rasterio
def test_georeference_transform_matches_the_geotiff(tmp_path):
    path = write_geotiff(tmp_path / "dem.tif", 4.0, 2.5)
    with rasterio.open(path) as src:
        transform = tuple(src.transform)[:6]
    ref = georeference_of(read_dem(path))
    assert ref.transform == pytest.approx(transform, rel=0, abs=1e-9)
    assert ref.x[0] == pytest.approx(WEST + 2.0) and ref.y[-1] == pytest.approx(
        SOUTH + (N_ROWS - 0.5) * 2.5
    )


def test_raster_matching(tmp_path):
    raster = read_raster(write_esri_ascii(tmp_path / "dem.asc", 10.0))
    grid = read_dem(tmp_path / "dem.asc")
    values = raster.at_nodes_of(grid)
    walls = read_dem(tmp_path / "dem.asc", nodata="wall").status_at_node == NodeStatus.CLOSED
    np.testing.assert_array_equal(np.isnan(values), walls)
    shifted = Raster(raster.values, (WEST, SOUTH), raster.xy_spacing)
    with pytest.raises(ValueError, match="lower-left node"):
        shifted.at_nodes_of(grid, what="thickness")
    with pytest.raises(ValueError, match="thickness does not match the grid: shape"):
        Raster(raster.values[1:], raster.xy_of_lower_left, (10.0, 10.0)).at_nodes_of(
            grid, what="thickness"
        )
