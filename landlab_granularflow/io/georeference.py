"""Where a grid lies on the Earth: its coordinate reference system, origin and spacing.

A :class:`~landlab.RasterModelGrid` already knows its origin
(``xy_of_lower_left``, the centre of node 0) and spacing (``dx``, ``dy``)
but has no place for a coordinate reference system (CRS). This package keeps
the CRS as a zero-dimensional string field at the grid,
``grid.at_grid["georeference__crs"]`` (:data:`CRS_FIELD`), so that it travels
with the grid through copies, pickles and ``grid.as_dataset()``.
:func:`georeference_of` gathers the three pieces into a :class:`Georeference`
for writers (NetCDF, GeoTIFF) and plots.

The CRS string is one that ``pyproj.CRS.from_user_input`` and
``rasterio.crs.CRS.from_user_input`` accept: ``"EPSG:<code>"`` where the file
names a code (or matches one exactly), otherwise the WKT found in the file.
"""

from dataclasses import dataclass

import numpy as np

#: Name of the at-grid field that holds the CRS string.
CRS_FIELD = "georeference__crs"

#: Least confidence (percent) of pyproj's match of a CRS to an EPSG code for
#: two CRSs of the same code to count as the same.
EPSG_CONFIDENCE = 90
#: Largest move of a position (m) by which two CRSs still count as the same.
SAME_POSITION = 1e-3
#: How a WKT string of a geographic (degrees) CRS starts.
_GEOGRAPHIC_WKT = ("GEOGCS", "GEOGCRS", "GEODCRS", "GEODETICCRS")


@dataclass(frozen=True)
class Georeference:
    """Georeferencing of a raster whose nodes are pixel centres.

    Attributes
    ----------
    crs : str or None
        Coordinate reference system, ``"EPSG:<code>"`` or WKT; None if unknown.
    xy_of_lower_left : tuple of float
        Coordinates of the lower-left (south-west) node, i.e. the centre of
        the lower-left pixel, in CRS units (m for a projected CRS).
    xy_spacing : tuple of float
        Node spacing ``(dx, dy)``, CRS units.
    shape : tuple of int
        ``(n_rows, n_cols)``.
    """

    crs: str | None
    xy_of_lower_left: tuple[float, float]
    xy_spacing: tuple[float, float]
    shape: tuple[int, int]

    @property
    def x(self):
        """Node x coordinates of the columns, west to east (1-D ndarray)."""
        return self.xy_of_lower_left[0] + self.xy_spacing[0] * np.arange(self.shape[1])

    @property
    def y(self):
        """Node y coordinates of the rows, south to north (1-D ndarray)."""
        return self.xy_of_lower_left[1] + self.xy_spacing[1] * np.arange(self.shape[0])

    @property
    def extent(self):
        """``(x_min, y_min, x_max, y_max)`` of the nodes, CRS units."""
        x, y = self.x, self.y
        return (float(x[0]), float(y[0]), float(x[-1]), float(y[-1]))

    @property
    def transform(self):
        """GDAL geotransform of the north-up raster, top row first.

        ``(dx, 0, west edge, 0, -dy, north edge)``: the six numbers of
        ``rasterio.Affine(a, b, c, d, e, f)``.
        """
        dx, dy = self.xy_spacing
        west = self.xy_of_lower_left[0] - 0.5 * dx
        north = self.xy_of_lower_left[1] + (self.shape[0] - 0.5) * dy
        return (dx, 0.0, west, 0.0, -dy, north)

    @property
    def is_geographic(self):
        """True if the CRS is known to be geographic (coordinates in degrees)."""
        return names_geographic_crs(self.crs)


def names_geographic_crs(crs):
    """True if a CRS string is known to be geographic: EPSG:4326 or a geographic WKT.

    Read from the text alone, without a projection library.

    Examples
    --------
    >>> names_geographic_crs("EPSG:4326"), names_geographic_crs("EPSG:2056")
    (True, False)
    >>> names_geographic_crs('GEOGCS["WGS 84", ...]'), names_geographic_crs(None)
    (True, False)
    """
    text = (crs or "").lstrip().upper()
    return text.startswith(_GEOGRAPHIC_WKT) or text == "EPSG:4326"


def same_crs(first, second, *, extent=None):
    """True if two CRS strings describe the same coordinate reference system.

    As GIS software takes them. With ``pyproj`` installed, two CRSs are the
    same when pyproj finds the definitions equal (axis order aside), when
    both resolve to the same EPSG code with a confidence of 90 % or more
    (the ESRI WKT of a shapefile's ``.prj`` names the datum of EPSG:31287
    ``D_MGI`` where EPSG's says ``MGI``, and pyproj's comparison fails on
    that alone), or, given ``extent``, when the transformation from one to
    the other moves no corner of the extent, nor its centre, by more than
    :data:`SAME_POSITION` (a millimetre; 1e-8 degrees in a geographic CRS).
    Without pyproj the strings are compared, ignoring case and surrounding
    blanks.

    Parameters
    ----------
    first, second : str
        ``"EPSG:<code>"``, WKT or anything ``pyproj.CRS.from_user_input`` reads.
    extent : tuple of float, optional
        ``(x_min, y_min, x_max, y_max)`` in the coordinates of ``first``: the
        region where positions must agree (a DEM's, say).

    Returns
    -------
    bool

    Examples
    --------
    >>> same_crs("EPSG:2056", "epsg:2056"), same_crs("EPSG:2056", "EPSG:21781")
    (True, False)
    """
    try:
        import pyproj
    except ImportError:
        return _same_text(first, second)
    try:
        one, other = pyproj.CRS.from_user_input(first), pyproj.CRS.from_user_input(second)
    except pyproj.exceptions.CRSError:
        return _same_text(first, second)
    if one.equals(other, ignore_axis_order=True):
        return True
    code = one.to_epsg(min_confidence=EPSG_CONFIDENCE)
    if code is not None and code == other.to_epsg(min_confidence=EPSG_CONFIDENCE):
        return True
    return extent is not None and _same_positions(pyproj, one, other, extent)


def _same_text(first, second):
    return first.strip().upper() == second.strip().upper()


def _same_positions(pyproj, one, other, extent):
    """True if ``one`` to ``other`` moves no corner or the centre of ``extent`` measurably."""
    x_min, y_min, x_max, y_max = extent
    x = np.array([x_min, x_max, x_min, x_max, 0.5 * (x_min + x_max)])
    y = np.array([y_min, y_min, y_max, y_max, 0.5 * (y_min + y_max)])
    try:
        moved = pyproj.Transformer.from_crs(one, other, always_xy=True).transform(x, y)
    except pyproj.exceptions.ProjError:
        return False
    tolerance = SAME_POSITION if other.is_projected else SAME_POSITION / 1e5
    move = np.hypot(moved[0] - x, moved[1] - y)
    return bool(np.all(np.isfinite(move)) and move.max() <= tolerance)


def short_crs(crs):
    """A CRS for a one-line message: its name (from the WKT) or the string itself.

    Examples
    --------
    >>> import pyproj
    >>> short_crs("EPSG:2056"), short_crs(pyproj.CRS.from_epsg(2056).to_wkt())
    ('EPSG:2056', "'CH1903+ / LV95'")
    """
    text = " ".join(crs.split())
    if text.startswith("EPSG:") or len(text) <= 60:
        return text
    # A WKT starts with KEYWORD["name", ...: its name is enough to tell it.
    start = text.find('"')
    end = text.find('"', start + 1)
    return f"{text[start + 1 : end]!r}" if 0 <= start < end else text[:60] + "..."


def set_crs(grid, crs):
    """Store (or, with None, remove) the coordinate reference system of a grid.

    Parameters
    ----------
    grid : RasterModelGrid
        The grid.
    crs : str or None
        ``"EPSG:<code>"`` or WKT.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 4))
    >>> set_crs(grid, "EPSG:2056")
    >>> str(grid.at_grid[CRS_FIELD])
    'EPSG:2056'
    >>> set_crs(grid, None)
    >>> CRS_FIELD in grid.at_grid
    False
    """
    if crs is None:
        if CRS_FIELD in grid.at_grid:
            grid.at_grid.pop(CRS_FIELD)
        return
    if not isinstance(crs, str) or not crs.strip():
        raise ValueError(f"crs must be a non-empty WKT or 'EPSG:<code>' string (got {crs!r})")
    grid.at_grid[CRS_FIELD] = np.array(crs.strip())


def georeference_of(grid):
    """Georeferencing of a raster grid: CRS, lower-left node, spacing and shape.

    Parameters
    ----------
    grid : RasterModelGrid
        A grid, typically from :func:`~landlab_granularflow.io.read_dem`.

    Returns
    -------
    Georeference
        ``crs`` is None where the grid has no :data:`CRS_FIELD`.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 4), xy_spacing=(2.0, 5.0), xy_of_lower_left=(10.0, 20.0))
    >>> set_crs(grid, "EPSG:32632")
    >>> ref = georeference_of(grid)
    >>> ref.crs, ref.xy_of_lower_left, ref.xy_spacing, ref.shape
    ('EPSG:32632', (10.0, 20.0), (2.0, 5.0), (3, 4))
    >>> ref.y.tolist(), ref.transform
    ([20.0, 25.0, 30.0], (2.0, 0.0, 9.0, 0.0, -5.0, 32.5))
    """
    crs = str(grid.at_grid[CRS_FIELD]) if CRS_FIELD in grid.at_grid else None
    return Georeference(
        crs=crs,
        xy_of_lower_left=tuple(float(v) for v in grid.xy_of_lower_left),
        xy_spacing=(float(grid.dx), float(grid.dy)),
        shape=tuple(int(n) for n in grid.shape),
    )
