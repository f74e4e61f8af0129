"""Export the maps of a run as GeoTIFF or ESRI ASCII rasters for a GIS.

:func:`export_maps` writes one single-band raster per hazard map
(``max_depth``, ``max_speed``, ``max_pressure``, ``max_momentum_flux``,
``arrival_time``) and one of the final deposit (``final_depth``), each with
the run's CRS and the transform of its grid (nodes are pixel centres, as
:func:`~landlab_granularflow.io.read_dem` reads them), north row first, as
QGIS and GDAL expect.

* ``"geotiff"``: written with ``rasterio`` (``pip install
  "landlab-granularflow[geotiff]"``) in the dtype of the map (float64 for a
  run in double precision), deflate-compressed, NaN as NoData (the cells an
  arrival time never reached); the band carries the map's units and long
  name. The values read back are the dataset's, bit for bit.
* ``"asc"``: ESRI ASCII grids (through :func:`landlab.io.esri_ascii.dump`,
  every value with 19 significant digits, so float64 values come back
  exactly), NaN written as :data:`ASCII_NODATA`, and a ``.prj`` file with
  the CRS in ESRI's WKT (which needs ``pyproj``). ESRI ASCII has a single
  cell size: the grid's ``dx`` and ``dy`` must be equal.
"""

from pathlib import Path

import numpy as np
import xarray as xr
from landlab import RasterModelGrid
from landlab.io import esri_ascii

from .dem import import_rasterio
from .runfile import RUN_MAPS
from .runfile import open_run
from .runfile import run_georeference

#: File suffix of each export format.
EXPORT_FORMATS = {"geotiff": ".tif", "asc": ".asc"}
#: Value written for NaN (no data) in ESRI ASCII grids.
ASCII_NODATA = -9999.0


def export_maps(run, folder, *, fmt="geotiff", prefix=None, variables=RUN_MAPS):
    """Write the hazard maps and the final deposit of a run as rasters.

    Parameters
    ----------
    run : xarray.Dataset, str or os.PathLike
        The run, or the path of its NetCDF file.
    folder : str or os.PathLike
        Output folder (created if missing); existing files are overwritten.
    fmt : {"geotiff", "asc"}, optional
        Raster format (see the module docstring).
    prefix : str, optional
        Start of the file names, ``<prefix>_<variable>.tif``; default: the
        stem of the run's file, none for a Dataset.
    variables : sequence of str, optional
        The maps to write (default :data:`~landlab_granularflow.io.runfile.RUN_MAPS`).

    Returns
    -------
    list of pathlib.Path
        The rasters written (without the ``.prj`` files).

    Raises
    ------
    ValueError
        If ``run`` is not a run, ``fmt`` is unknown, a variable is not a map
        of the run, or (ESRI ASCII) ``dx != dy``.
    ImportError
        If the library a format needs is missing.

    Examples
    --------
    >>> import tempfile
    >>> from landlab_granularflow import Recorder, ShallowGranularFlow
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 4), xy_spacing=5.0)
    >>> _ = grid.add_zeros("topographic__elevation", at="node")
    >>> _ = grid.add_ones("granular_flow__depth", at="node")
    >>> ds = Recorder(ShallowGranularFlow(grid)).to_dataset()
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     paths = export_maps(ds, folder, fmt="asc", prefix="run")
    ...     print([p.name for p in paths])
    ...     print(paths[-1].read_text().splitlines()[:3])
    ['run_max_depth.asc', 'run_max_speed.asc', 'run_max_pressure.asc',
     'run_max_momentum_flux.asc', 'run_arrival_time.asc', 'run_final_depth.asc']
    ['NROWS 3', 'NCOLS 4', 'CELLSIZE 5.0']
    """
    if fmt not in EXPORT_FORMATS:
        raise ValueError(f"fmt must be one of {sorted(EXPORT_FORMATS)} (got {fmt!r})")
    if prefix is None and not isinstance(run, xr.Dataset):
        prefix = Path(run).stem
    ds = open_run(run)
    unknown = [
        name for name in variables if name not in ds.data_vars or ds[name].dims != ("y", "x")
    ]
    if unknown:
        raise ValueError(f"not maps (y, x) of the run: {', '.join(unknown)}")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    write = _write_geotiff if fmt == "geotiff" else _write_ascii
    written = []
    for name in variables:
        stem = f"{prefix}_{name}" if prefix else name
        path = folder / f"{stem}{EXPORT_FORMATS[fmt]}"
        write(ds, name, path)
        written.append(path)
    return written


def _write_geotiff(ds, name, path):
    rasterio = import_rasterio()
    reference = run_georeference(ds)
    values = ds[name].values
    profile = {
        "driver": "GTiff",
        "height": reference.shape[0],
        "width": reference.shape[1],
        "count": 1,
        "dtype": values.dtype.name,
        "crs": None if reference.crs is None else rasterio.crs.CRS.from_user_input(reference.crs),
        "transform": rasterio.Affine(*reference.transform),
        "nodata": np.nan,
        "compress": "deflate",
    }
    with rasterio.open(path, "w", **profile) as raster:
        raster.write(values[::-1], 1)  # the north row first
        raster.set_band_description(1, ds[name].attrs.get("long_name", name))
        raster.units = (ds[name].attrs.get("units", ""),)


def _write_ascii(ds, name, path):
    reference = run_georeference(ds)
    dx, dy = reference.xy_spacing
    if dx != dy:
        raise ValueError(
            f"ESRI ASCII grids have square cells; this run's are {dx:g} m x {dy:g} m: "
            "export it as GeoTIFF"
        )
    grid = RasterModelGrid(
        reference.shape, xy_spacing=dx, xy_of_lower_left=reference.xy_of_lower_left
    )
    values = np.where(np.isnan(ds[name].values), ASCII_NODATA, ds[name].values)
    grid.add_field(name, values.ravel(), at="node")
    with open(path, "w") as stream:
        esri_ascii.dump(grid, stream, at="node", name=name, nodata_value=ASCII_NODATA)
    if reference.crs is not None:
        path.with_suffix(".prj").write_text(_esri_wkt(reference.crs))


def _esri_wkt(crs):
    """The CRS in the WKT dialect of ESRI ``.prj`` files, which GDAL and QGIS read."""
    try:
        import pyproj
    except ImportError as error:
        raise ImportError(
            "writing the .prj file of an ESRI ASCII grid needs pyproj; install it with "
            'pip install "landlab-granularflow[geotiff]"'
        ) from error
    return pyproj.CRS.from_user_input(crs).to_wkt("WKT1_ESRI")
