"""Maps exported as GeoTIFF and ESRI ASCII read back equal to the run's, in its CRS and cells."""

import numpy as np
import pytest
import rioxarray

from landlab_granularflow.io import read_raster
from landlab_granularflow.io.export import export_maps
from landlab_granularflow.io.georeference import same_crs
from landlab_granularflow.io.netcdf import read_run
from landlab_granularflow.io.netcdf import write_run
from landlab_granularflow.io.runfile import RUN_MAPS

from ..synthetic_runs import plane
from ..synthetic_runs import synthetic_run

SHAPE = (7, 9)


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    """A run file whose maps hold values that no decimal format rounds exactly."""
    rng = np.random.default_rng(18)
    release = np.zeros(SHAPE, dtype=bool)
    release[3, 1:3] = True
    maps = {name: rng.random(SHAPE) * 10.0 ** rng.uniform(-3, 4) for name in RUN_MAPS}
    maps["arrival_time"][~release] = np.nan
    maps["arrival_time"][:2] = np.nan
    maps["arrival_time"][release] = 0.0
    ds = synthetic_run(plane(SHAPE, 5.0, 25.0, origin=(2_612_001.0, 1_178_002.5)), spacing=5.0,
                       origin=(2_612_001.0, 1_178_002.5), release=release, **maps)  # fmt: skip
    return write_run(ds, tmp_path_factory.mktemp("export") / "slide.nc")


def test_geotiffs_equal_the_netcdf_maps_bitwise(run_file, tmp_path):
    ds = read_run(run_file)
    written = export_maps(run_file, tmp_path)
    assert [p.name for p in written] == [f"slide_{name}.tif" for name in RUN_MAPS]
    for name, path in zip(RUN_MAPS, written, strict=True):
        with rioxarray.open_rasterio(path, masked=False) as raster:
            band = raster.squeeze("band", drop=True)
            values = band.values[::-1]  # north row first in the file
            assert values.dtype == ds[name].dtype == np.float64
            assert np.array_equal(values.view(np.uint64), ds[name].values.view(np.uint64)), name
            assert raster.rio.crs.to_epsg() == 2056
            # Cell centres: the node coordinates of the run.
            np.testing.assert_allclose(band["x"].values, ds["x"].values, rtol=0, atol=1e-9)
            np.testing.assert_allclose(band["y"].values[::-1], ds["y"].values, rtol=0, atol=1e-9)
            assert raster.rio.resolution() == (5.0, -5.0)
            assert raster.attrs["units"] == ds[name].attrs["units"]
            assert raster.attrs["long_name"] == ds[name].attrs["long_name"]
    assert np.isnan(ds["arrival_time"].values).sum() == SHAPE[0] * SHAPE[1] - 2


def test_ascii_grids_read_back_equal(run_file, tmp_path):
    ds = read_run(run_file)
    written = export_maps(ds, tmp_path / "asc", fmt="asc")
    assert [p.name for p in written] == [f"{name}.asc" for name in RUN_MAPS]
    for name, path in zip(RUN_MAPS, written, strict=True):
        raster = read_raster(path)
        np.testing.assert_array_equal(raster.values, ds[name].values)  # NaN where NaN
        assert raster.xy_of_lower_left == (2_612_001.0, 1_178_002.5)
        assert raster.xy_spacing == (5.0, 5.0)
        assert same_crs(raster.crs, "EPSG:2056")
        assert raster.crs.startswith('PROJCS["CH1903+_LV95"')  # ESRI's WKT dialect


def test_export_errors(run_file, tmp_path):
    text = tmp_path / "notes.nc"
    text.write_text("text")
    with pytest.raises(ValueError, match="is not the NetCDF file of a run"):
        export_maps(text, tmp_path)
    with pytest.raises(ValueError, match="fmt must be one of"):
        export_maps(run_file, tmp_path, fmt="png")
    with pytest.raises(ValueError, match="not maps .y, x. of the run: depth"):
        export_maps(run_file, tmp_path, variables=["max_depth", "depth"])
    rectangular = synthetic_run(np.zeros(SHAPE), spacing=(2.0, 3.0))
    with pytest.raises(ValueError, match="square cells; this run's are 2 m x 3 m"):
        export_maps(rectangular, tmp_path, fmt="asc")
