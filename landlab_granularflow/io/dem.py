"""Read DEMs and other single-band rasters onto Landlab raster grids.

Three formats are read, chosen from the file suffix or ``fmt``:

* ``"esri_ascii"`` (``.asc``) through :mod:`landlab.io.esri_ascii`; a
  sidecar ``.prj`` file, where present, gives the CRS;
* ``"geotiff"`` (``.tif``, ``.tiff``) through ``rasterio``, an optional
  dependency: ``pip install "landlab-granularflow[geotiff]"``;
* ``"netcdf"`` (``.nc``, ``.nc4``, ``.cdf``) through :mod:`xarray`; the
  variable is named or is the only two-dimensional one, its last two
  dimensions are ``(y, x)`` with evenly spaced 1-D coordinates (pixel
  centres), and the CRS comes from the CF ``grid_mapping`` variable
  (its ``landlab_crs``, ``crs_wkt``, ``spatial_ref`` or ``epsg_code``
  attribute) or else from global attributes of those names.

**Row order.** GeoTIFF and most NetCDF rasters store the northern row first;
Landlab numbers nodes from the south-west corner, row by row. Every reader
returns a :class:`Raster` whose ``values[0, 0]`` is the south-west pixel,
whatever the file's order (the NetCDF order is read from its coordinates).

**Nodes are pixel centres**: ``xy_of_lower_left`` is the centre of the
south-west pixel, so that a raster and the grid built from it share their
coordinates (as :func:`landlab.io.esri_ascii.load` does with ``at="node"``).

**No data.** Cells equal to the file's NoData value (or to ``nodata_value``),
and NaN cells, have no elevation. :func:`read_dem` makes them open boundary
nodes by default (``nodata="open"``: Landlab's FIXED_VALUE, through which
material leaves the grid and is counted in ``volume_outflow``, as it does
through the grid's own perimeter), or walls with ``nodata="wall"`` (CLOSED
nodes, for NoData that marks an obstacle). The choice applies to every
NoData cell, at the edge of the DEM and in holes inside it.

Either way the NoData cells receive a finite elevation that continues the
valid terrain (:func:`continued_elevation`). The solver takes the slope and
curvature of a valid cell from its neighbours, open nodes included, so a
NoData cell next to valid ones is set by linear extrapolation: the central
slope of the last valid cell then equals its one-sided slope inside the DEM
and its second difference is zero, and a flow leaves as if the DEM went on
with the same slope (a plane is continued exactly). Cells farther from the
data enter no difference of a valid cell; they take the value of the
nearest filled cell, so that no extrapolated relief grows across a large
NoData area. Walls never enter a difference, and their elevation only
shows in maps.
"""

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr
from landlab import NodeStatus
from landlab import RasterModelGrid
from landlab.io import esri_ascii
from scipy import ndimage

from .georeference import Georeference
from .georeference import set_crs

#: Formats read by :func:`read_raster`, by file suffix.
#: Most header lines an ESRI ASCII grid may have (GDAL's ``dx``, ``dy`` add one).
_HEADER_LINES = 8
FORMAT_OF_SUFFIX = {
    ".asc": "esri_ascii",
    ".tif": "geotiff",
    ".tiff": "geotiff",
    ".nc": "netcdf",
    ".nc4": "netcdf",
    ".cdf": "netcdf",
}
#: Relative tolerance on the regularity of coordinates and on matching grids.
SPACING_RTOL = 1e-6
#: What :func:`read_dem` makes of NoData cells: open boundary nodes or walls.
NODATA_MODES = ("open", "wall")
_STATUS_OF_NODATA = {"open": NodeStatus.FIXED_VALUE, "wall": NodeStatus.CLOSED}
#: The eight neighbours ``(row, column)`` of a cell, the four along the axes first.
_AXIS_STEPS = ((0, 1), (0, -1), (1, 0), (-1, 0))
_DIAGONAL_STEPS = ((1, 1), (1, -1), (-1, 1), (-1, -1))


@dataclass(frozen=True)
class Raster:
    """A single-band raster in Landlab's node order.

    Attributes
    ----------
    values : ndarray of float, shape (n_rows, n_cols)
        Cell values; ``values[0, 0]`` is the south-west cell, rows run
        south to north; NaN where the file has no data.
    xy_of_lower_left : tuple of float
        Centre of the south-west cell, CRS units.
    xy_spacing : tuple of float
        Cell size ``(dx, dy)``, CRS units (both > 0).
    crs : str or None
        ``"EPSG:<code>"`` or WKT, None if the file has none.
    """

    values: np.ndarray
    xy_of_lower_left: tuple[float, float]
    xy_spacing: tuple[float, float]
    crs: str | None = None

    @property
    def shape(self):
        """``(n_rows, n_cols)``."""
        return self.values.shape

    @property
    def georeference(self):
        """The raster's :class:`~landlab_granularflow.io.Georeference`."""
        return Georeference(self.crs, self.xy_of_lower_left, self.xy_spacing, self.shape)

    def at_nodes_of(self, grid, what="raster"):
        """The values as a node array of ``grid``, which must have the same geometry.

        Parameters
        ----------
        grid : RasterModelGrid
            A grid with the raster's shape, spacing and lower-left node.
        what : str, optional
            Name of the raster in error messages.

        Returns
        -------
        ndarray of float, shape (n_nodes,)
            A copy; NaN where the raster has no data.

        Raises
        ------
        ValueError
            If shape, spacing or origin differ (origin and spacing to a
            relative tolerance of :data:`SPACING_RTOL` of the spacing).

        Examples
        --------
        >>> from landlab import RasterModelGrid
        >>> raster = Raster(np.arange(6.0).reshape(2, 3), (0.0, 0.0), (1.0, 1.0))
        >>> raster.at_nodes_of(RasterModelGrid((2, 3))).tolist()
        [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
        >>> raster.at_nodes_of(RasterModelGrid((2, 3), xy_spacing=2.0))
        Traceback (most recent call last):
        ...
        ValueError: raster does not match the grid: spacing (1.0, 1.0) m, grid (2.0, 2.0) m
        """
        checks = {
            "shape": (self.shape, tuple(grid.shape)),
            "spacing": (self.xy_spacing, (float(grid.dx), float(grid.dy))),
            "lower-left node": (self.xy_of_lower_left, tuple(map(float, grid.xy_of_lower_left))),
        }
        tolerance = SPACING_RTOL * min(grid.dx, grid.dy)
        for label, (mine, theirs) in checks.items():
            if not np.allclose(mine, theirs, rtol=0.0, atol=tolerance):
                unit = "" if label == "shape" else " m"
                raise ValueError(
                    f"{what} does not match the grid: {label} {mine}{unit}, grid {theirs}{unit}"
                )
        return np.array(self.values, dtype=float).ravel()


def read_raster(path, *, fmt=None, variable=None, band=1, nodata_value=None):
    """Read a single-band raster file, south-west cell first.

    Parameters
    ----------
    path : str or os.PathLike
        ESRI ASCII, GeoTIFF or NetCDF file.
    fmt : {"esri_ascii", "geotiff", "netcdf"}, optional
        File format; by default taken from the suffix (:data:`FORMAT_OF_SUFFIX`).
    variable : str, optional
        NetCDF variable to read; by default the only 2-D variable.
    band : int, optional
        GeoTIFF band, counted from 1.
    nodata_value : float, optional
        A value that marks missing cells in addition to the NoData value
        the file's header declares (compared to a relative tolerance of
        1e-6), for files that declare none or the wrong one.

    Returns
    -------
    Raster

    Raises
    ------
    ValueError
        For an unknown format, a rotated or unevenly spaced raster, or a
        NetCDF file without a suitable variable.
    ImportError
        For a GeoTIFF when rasterio is not installed.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"raster file not found: {str(path)!r}")
    fmt = _format_of(path, fmt)
    if fmt == "esri_ascii":
        raster = _read_esri_ascii(path)
    elif fmt == "geotiff":
        raster = _read_geotiff(path, band)
    else:
        raster = _read_netcdf(path, variable)
    if nodata_value is not None:
        values = raster.values.copy()
        values[np.isclose(values, nodata_value, rtol=1e-6, atol=0.0)] = np.nan
        raster = Raster(values, raster.xy_of_lower_left, raster.xy_spacing, raster.crs)
    return raster


def read_dem(
    path,
    *,
    fmt=None,
    variable=None,
    band=1,
    nodata="open",
    nodata_value=None,
    name="topographic__elevation",
):
    """Read a DEM into a RasterModelGrid; NoData cells become open nodes or walls.

    Parameters
    ----------
    path : str or os.PathLike
        ESRI ASCII (``.asc``), GeoTIFF (``.tif``) or NetCDF (``.nc``) file
        of elevations, m.
    fmt, variable, band, nodata_value
        As for :func:`read_raster`.
    nodata : {"open", "wall"}, optional
        What the NoData cells become (see :func:`grid_from_raster`): open
        boundary nodes through which material leaves (the default), or
        walls.
    name : str, optional
        Name of the at-node elevation field.

    Returns
    -------
    RasterModelGrid
        Nodes at the pixel centres, spacing and lower-left node from the
        file, the CRS (if any) in ``grid.at_grid["georeference__crs"]``
        (read it with :func:`~landlab_granularflow.io.georeference_of`).
        Perimeter nodes keep Landlab's default (open) status.

    Warns
    -----
    UserWarning
        If the CRS is geographic: the spacing is then in degrees, which the
        flow model cannot use; reproject the DEM first.

    Examples
    --------
    The north-east cell has no data; it becomes an open node whose
    elevation continues the row's slope of 1 m per cell:

    >>> import tempfile
    >>> from pathlib import Path
    >>> text = '''NCOLS 3
    ... NROWS 2
    ... XLLCORNER 100.0
    ... YLLCORNER 200.0
    ... CELLSIZE 10.0
    ... NODATA_VALUE -9999
    ... 4.0 5.0 -9999
    ... 1.0 2.0 3.0
    ... '''
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     dem = Path(folder) / "dem.asc"
    ...     _ = dem.write_text(text)
    ...     grid = read_dem(dem)
    ...     walled = read_dem(dem, nodata="wall")
    >>> from landlab_granularflow.io import georeference_of
    >>> georeference_of(grid).xy_of_lower_left, float(grid.dx)
    ((105.0, 205.0), 10.0)
    >>> grid.at_node["topographic__elevation"].tolist()
    [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    >>> NodeStatus(grid.status_at_node[5]).name, NodeStatus(walled.status_at_node[5]).name
    ('FIXED_VALUE', 'CLOSED')
    """
    raster = read_raster(path, fmt=fmt, variable=variable, band=band, nodata_value=nodata_value)
    if raster.georeference.is_geographic:
        warnings.warn(
            f"DEM {str(path)!r} has a geographic CRS: its cell size "
            f"{raster.xy_spacing} is in degrees, not metres; reproject it to a "
            "projected CRS before running the flow model",
            UserWarning,
            stacklevel=2,
        )
    return grid_from_raster(raster, nodata=nodata, name=name, what=f"DEM {str(path)!r}")


def grid_from_raster(
    raster, *, nodata="open", name="topographic__elevation", units="m", what="raster"
):
    """Build a RasterModelGrid from a :class:`Raster`; NaN cells become open nodes or walls.

    Parameters
    ----------
    raster : Raster
        The raster (south-west cell first).
    nodata : {"open", "wall"}, optional
        Status of the NaN (NoData) cells: ``"open"`` makes them FIXED_VALUE
        boundary nodes, through which material leaves the grid as through
        its perimeter; ``"wall"`` makes them CLOSED nodes. Their values are
        filled by :func:`continued_elevation` in both cases.
    name : str, optional
        Name of the at-node field that receives the values.
    units : str, optional
        Units of the field.
    what : str, optional
        Name of the raster in error messages.

    Returns
    -------
    RasterModelGrid

    Raises
    ------
    ValueError
        If ``nodata`` is not one of :data:`NODATA_MODES`, or the raster
        has no valid cell.

    Examples
    --------
    >>> raster = Raster(np.array([[1.0, np.nan], [3.0, 4.0]]), (0.0, 0.0), (2.0, 1.0))
    >>> grid = grid_from_raster(raster, nodata="wall")
    >>> float(grid.dx), float(grid.dy)
    (2.0, 1.0)
    >>> grid.at_node["topographic__elevation"].tolist()
    [1.0, 2.5, 3.0, 4.0]
    >>> grid.status_at_node.tolist()
    [1, 4, 1, 1]
    """
    if nodata not in NODATA_MODES:
        raise ValueError(
            f"nodata must be one of {list(NODATA_MODES)} (got {nodata!r}); "
            "a value that marks NoData cells is nodata_value"
        )
    valid = np.isfinite(raster.values)
    if not valid.any():
        raise ValueError(f"{what} holds no valid cell (all NoData or NaN)")
    grid = RasterModelGrid(
        raster.shape, xy_spacing=raster.xy_spacing, xy_of_lower_left=raster.xy_of_lower_left
    )
    grid.add_field(name, continued_elevation(raster.values).ravel(), at="node", units=units)
    grid.status_at_node[~valid.ravel()] = _STATUS_OF_NODATA[nodata]
    set_crs(grid, raster.crs)
    return grid


def continued_elevation(values):
    """Copy of a 2-D raster with its NaN cells filled by continuing the valid cells.

    A NaN cell next to valid cells takes the mean of the linear
    extrapolations ``2 z1 - z2`` from its valid neighbours ``z1`` whose next
    cell on, ``z2``, is valid too; where there is no such pair, the mean of
    the neighbours themselves. Neighbours along the rows and columns are
    used first, the diagonal ones only by a cell that touches the data at a
    corner alone. Every other NaN cell takes the value of the nearest filled
    cell.

    Extrapolating keeps, at the last valid cell, the central difference
    equal to the one-sided difference inside the data and the second
    difference zero: the slopes the flow sees next to a NoData edge are
    those of the DEM, and a plane is continued exactly. The cells beyond
    the first ring enter no difference of a valid cell; the nearest value
    keeps them from running off to extreme elevations.

    Parameters
    ----------
    values : ndarray of float, shape (n_rows, n_cols)
        Elevations, m; NaN where there is no data (at least one cell valid).

    Returns
    -------
    ndarray of float, shape (n_rows, n_cols)

    Examples
    --------
    >>> z = np.array([[0.0, 1.0, np.nan, np.nan], [0.0, 1.0, 2.0, np.nan]])
    >>> continued_elevation(z).tolist()
    [[0.0, 1.0, 2.0, 2.0], [0.0, 1.0, 2.0, 3.0]]
    """
    values = np.array(values, dtype=float)
    missing = np.isnan(values)
    if not missing.any():
        return values
    padded = np.pad(values, 2, constant_values=np.nan)
    ring = np.full(values.shape, np.nan)
    for steps in (_AXIS_STEPS, _DIAGONAL_STEPS):
        for linear in (True, False):
            total, count = _extrapolations(padded, steps, linear)
            ring = np.where(np.isnan(ring) & (count > 0), total / np.maximum(count, 1), ring)
    filled = np.where(missing, ring, values)
    return _fill_from_nearest(filled, np.isfinite(filled))


def _extrapolations(padded, steps, linear):
    """Sum and number of the estimates of each cell from its neighbours at ``steps``.

    ``padded`` is the raster with a NaN rim two cells wide; the results
    have the raster's shape. With ``linear`` the estimates are ``2 z1 - z2``
    from the pairs of valid cells (neighbour ``z1``, next cell ``z2``), else
    the valid neighbours' values.
    """
    n_rows, n_cols = padded.shape[0] - 4, padded.shape[1] - 4

    def shifted(d_row, d_col):
        return padded[2 + d_row : 2 + d_row + n_rows, 2 + d_col : 2 + d_col + n_cols]

    total = np.zeros((n_rows, n_cols))
    count = np.zeros((n_rows, n_cols), dtype=int)
    for d_row, d_col in steps:
        near, far = shifted(d_row, d_col), shifted(2 * d_row, 2 * d_col)
        estimate, known = (
            (2.0 * near - far, np.isfinite(near + far)) if linear else (near, np.isfinite(near))
        )
        total += np.where(known, estimate, 0.0)
        count += known
    return total, count


def _fill_from_nearest(values, valid):
    """Copy of ``values`` with invalid cells set to the nearest valid value."""
    if valid.all():
        return np.array(values, dtype=float)
    nearest = ndimage.distance_transform_edt(~valid, return_distances=False, return_indices=True)
    return values[tuple(nearest)]


def _format_of(path, fmt):
    formats = sorted(set(FORMAT_OF_SUFFIX.values()))
    if fmt is None:
        fmt = FORMAT_OF_SUFFIX.get(path.suffix.lower())
        if fmt is None:
            raise ValueError(
                f"cannot tell the format of {str(path)!r} from its suffix; "
                f"name it with fmt= (one of {formats}) or use one of the suffixes "
                f"{sorted(FORMAT_OF_SUFFIX)}"
            )
    if fmt not in formats:
        raise ValueError(f"fmt must be one of {formats} (got {fmt!r})")
    return fmt


def _without_nodata(values, nodata):
    values = np.array(values, dtype=float)
    if nodata is not None:
        values[values == nodata] = np.nan
    return values


def _read_esri_ascii(path):
    text, spacing = _with_cellsize(path.read_text())
    try:
        args, data = esri_ascii.lazy_loads(text, at="node", name="values")
        header = esri_ascii.parse(text)
    except (esri_ascii.EsriAsciiError, ValueError, TypeError) as error:
        raise ValueError(f"{str(path)!r} is not a valid ESRI ASCII grid: {error}") from error
    values = _without_nodata(data.reshape(args.shape), header.get("nodata_value"))
    projection = path.with_suffix(".prj")
    crs = (projection.read_text().strip() or None) if projection.is_file() else None
    lower_left, xy_spacing = tuple(args.xy_of_lower_left), tuple(args.xy_spacing)
    if spacing is not None:
        # Landlab placed the lower-left node half a cellsize (dx) from a corner.
        shift = 0.5 * (spacing[1] - spacing[0]) if "yllcorner" in header else 0.0
        lower_left, xy_spacing = (lower_left[0], lower_left[1] + shift), spacing
    return Raster(values, lower_left, xy_spacing, crs)


def _with_cellsize(text):
    """GDAL's header of cells that are not square (``dx``, ``dy``) as Landlab reads it.

    GDAL writes ``dx`` and ``dy`` instead of ``cellsize`` when the two
    differ; Landlab's reader knows only ``cellsize``. Returns the text with a
    ``cellsize`` line of ``dx`` in their place, and ``(dx, dy)``; the text as
    it is and None for a header with a ``cellsize``.

    Examples
    --------
    >>> text, spacing = _with_cellsize("ncols 2\\ndx 2.0\\ndy 3.0\\n1 2\\n")
    >>> text.splitlines()[:2], spacing
    (['ncols 2', 'cellsize 2.0'], (2.0, 3.0))
    """
    lines = text.splitlines(keepends=True)
    found = {}
    for index, line in enumerate(lines[:_HEADER_LINES]):
        words = line.split()
        if len(words) == 2 and words[0].lower() in ("dx", "dy"):
            found[words[0].lower()] = (index, words[1])
    if set(found) != {"dx", "dy"}:
        return text, None
    try:
        spacing = (float(found["dx"][1]), float(found["dy"][1]))
    except ValueError:
        return text, None  # the reader names the bad header
    (dx_line, dx_text), (dy_line, _) = found["dx"], found["dy"]
    lines[dx_line] = f"cellsize {dx_text}\n"
    del lines[dy_line]
    return "".join(lines), spacing


def import_rasterio():
    """The ``rasterio`` module, or an ImportError that says how to install it."""
    try:
        import rasterio
    except ImportError as error:
        raise ImportError(
            "reading or writing GeoTIFF files needs rasterio; install it with "
            'pip install "landlab-granularflow[geotiff]"'
        ) from error
    return rasterio


def _read_geotiff(path, band):
    rasterio = import_rasterio()
    with rasterio.open(path) as source:
        if not 1 <= band <= source.count:
            raise ValueError(f"band must be in 1..{source.count} for {str(path)!r} (got {band!r})")
        t = source.transform
        if t.b != 0.0 or t.d != 0.0:
            raise ValueError(
                f"{str(path)!r} is rotated or sheared (geotransform {tuple(t)[:6]}); "
                "warp it to a north-up raster first"
            )
        data = source.read(band, masked=True)
        values = np.ma.filled(data.astype(float), np.nan)
        crs = _crs_string(source.crs)
    # Pixel centres: the first column and row lie half a pixel inside the corner.
    return _oriented(values, (t.c + 0.5 * t.a, t.a), (t.f + 0.5 * t.e, t.e), crs)


def _crs_string(crs):
    """``"EPSG:<code>"`` for a CRS that exactly matches a code, else its WKT."""
    if crs is None:
        return None
    code = crs.to_epsg(confidence_threshold=100)
    return f"EPSG:{code}" if code else crs.to_wkt()


def _read_netcdf(path, variable):
    with xr.open_dataset(path) as dataset:
        name = _netcdf_variable(dataset, variable, path)
        array = dataset[name].squeeze(drop=True)
        if array.ndim != 2:
            raise ValueError(
                f"NetCDF variable {name!r} in {str(path)!r} has dimensions {array.dims}; "
                "a raster needs two (y, x) besides dimensions of length 1"
            )
        y_dim, x_dim = array.dims
        missing = [dim for dim in (y_dim, x_dim) if dim not in array.coords]
        if missing:
            raise ValueError(
                f"NetCDF variable {name!r} in {str(path)!r} has no coordinate values "
                f"for dimension(s) {missing}; the reader needs 1-D pixel-centre coordinates"
            )
        what = f"{str(path)!r} variable {name!r}"
        x_axis = _regular_axis(array[x_dim].values, x_dim, what)
        y_axis = _regular_axis(array[y_dim].values, y_dim, what)
        return _oriented(array.values.astype(float), x_axis, y_axis, _netcdf_crs(dataset, array))


def _netcdf_variable(dataset, variable, path):
    if variable is not None:
        if variable not in dataset.data_vars:
            raise ValueError(
                f"variable {variable!r} is not in {str(path)!r}; "
                f"its variables are {sorted(dataset.data_vars)}"
            )
        return variable
    rasters = [name for name, array in dataset.data_vars.items() if array.squeeze().ndim == 2]
    if len(rasters) != 1:
        raise ValueError(
            f"{str(path)!r} has {len(rasters)} two-dimensional variables {sorted(rasters)}; "
            "name the one to read with variable="
        )
    return rasters[0]


def _netcdf_crs(dataset, array):
    """CRS from the CF grid-mapping variable or the global attributes, if any."""
    mapping = array.attrs.get("grid_mapping") or array.encoding.get("grid_mapping")
    candidates = [dataset[mapping].attrs] if mapping in dataset.variables else []
    candidates.append(dataset.attrs)
    for attrs in candidates:
        for key in ("landlab_crs", "crs_wkt", "spatial_ref", "crs"):
            if isinstance(attrs.get(key), str) and attrs[key].strip():
                return attrs[key].strip()
        if "epsg_code" in attrs:
            code = str(attrs["epsg_code"]).upper().removeprefix("EPSG:")
            return f"EPSG:{code}"
    return None


def _regular_axis(coords, label, what):
    """``(first, step)`` of evenly spaced pixel-centre coordinates."""
    coords = np.asarray(coords, dtype=float)
    if coords.size < 2:
        raise ValueError(f"{what}: a raster needs at least two {label} coordinates")
    steps = np.diff(coords)
    step = (coords[-1] - coords[0]) / (coords.size - 1)
    if step == 0.0 or np.any(np.abs(steps - step) > SPACING_RTOL * abs(step)):
        raise ValueError(
            f"{what}: the {label} coordinates are not evenly spaced (steps from "
            f"{steps.min()} to {steps.max()}); a raster grid needs a constant spacing"
        )
    return float(coords[0]), float(step)


def _oriented(values, x_axis, y_axis, crs):
    """A Raster from values whose rows follow ``y_axis`` and columns ``x_axis``.

    Each axis is ``(first centre, step)``; a negative step (rows listed
    north to south, as in GeoTIFF) flips the values so that the south-west
    cell comes first.
    """
    (x0, dx), values = _ascending(values, *x_axis, axis=1)
    (y0, dy), values = _ascending(values, *y_axis, axis=0)
    return Raster(values, (x0, y0), (dx, dy), crs)


def _ascending(values, first, step, axis):
    if step < 0.0:
        last = first + step * (values.shape[axis] - 1)
        return (float(last), -float(step)), np.flip(values, axis=axis)
    return (float(first), float(step)), values
