"""Releases inside polygons: vertex lists, GeoJSON and shapefiles, with their CRS."""

import os
from collections.abc import Mapping

import numpy as np
from landlab import NodeStatus
from matplotlib.path import Path as _MplPath

from ..io.georeference import georeference_of
from ..io.vector import features_of
from ..io.vector import geometries_of
from ..io.vector import in_crs
from ..io.vector import read_vector_file
from .placement import release_where


def nodes_in_polygon(grid, polygon, *, holes=()):
    """Nodes whose centre lies inside a polygon.

    Parameters
    ----------
    grid : RasterModelGrid
        The grid; the polygon is in its coordinates (its CRS).
    polygon : sequence of (x, y), mapping, str or os.PathLike
        The area, one of:

        * a sequence of ``(x, y)`` vertices of one outer ring, m (closed or not);
        * a GeoJSON ``Polygon``, ``MultiPolygon``, ``Feature`` or
          ``FeatureCollection`` as a mapping, or any object with
          ``__geo_interface__`` (a ``pyshp`` shape, say);
        * the path of a GeoJSON file (``.geojson``, ``.json``) or of a
          shapefile (``.shp``, read with ``pyshp``); every polygon in the
          file is used.

        Inner rings (holes) of GeoJSON polygons are left out of the area.
    holes : sequence of sequences of (x, y), optional
        Inner rings of a polygon given as a vertex sequence.

    Returns
    -------
    ndarray of bool, shape (n_nodes,)

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((6, 6))
    >>> square = [(0.5, 0.5), (4.5, 0.5), (4.5, 4.5), (0.5, 4.5)]
    >>> hole = [(1.5, 1.5), (3.5, 1.5), (3.5, 3.5), (1.5, 3.5)]
    >>> int(nodes_in_polygon(grid, square).sum())
    16
    >>> int(nodes_in_polygon(grid, square, holes=[hole]).sum())
    12
    """
    points = np.column_stack((grid.x_of_node, grid.y_of_node))
    inside = np.zeros(grid.number_of_nodes, dtype=bool)
    for outer, *inner in _polygons(polygon, holes):
        area = _MplPath(outer).contains_points(points)
        for ring in inner:
            area &= ~_MplPath(ring).contains_points(points)
        inside |= area
    return inside


def release_from_polygon(
    grid,
    polygon,
    thickness=None,
    *,
    thickness_attribute=None,
    holes=(),
    thickness_is="bed_normal",
    add=False,
    reference_slope=None,
):
    """Release a thickness inside a polygon (holes respected).

    Parameters
    ----------
    grid : RasterModelGrid
        Grid with ``topographic__elevation`` (m).
    polygon, holes
        The area, as for :func:`nodes_in_polygon`, in the grid's coordinates.
        Where both the polygon (a file's ``.prj``, a GeoJSON ``"crs"``
        member) and the grid name a CRS and they differ (see
        :func:`~landlab_granularflow.io.georeference.same_crs`), the
        polygon's vertices are reprojected to the grid's CRS, with a
        warning that names both; a polygon without a CRS is taken to be
        in the grid's.
    thickness : float, str or array_like of float, optional
        Thickness, m, as for :func:`release_from_mask`.
    thickness_attribute : str, optional
        Instead of ``thickness``: the attribute of each polygon (the
        ``properties`` of a GeoJSON feature, a field of a shapefile) that
        holds its thickness, m (a number >= 0). The polygons must not
        overlap.
    thickness_is, add, reference_slope
        As for :func:`release_from_mask`.

    Returns
    -------
    float
        Volume released inside the polygon, m^3.

    Raises
    ------
    ValueError
        If the polygon contains no core node (often a polygon in another
        CRS that neither file names), not exactly one of
        ``thickness`` and ``thickness_attribute`` is given, or a polygon's
        attribute is missing or not a thickness.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((6, 6), xy_spacing=2.0)
    >>> _ = grid.add_zeros("topographic__elevation", at="node")
    >>> triangle = {"type": "Polygon", "coordinates": [[(1, 1), (10, 1), (1, 10), (1, 1)]]}
    >>> release_from_polygon(grid, triangle, 1.0)  # 10 core nodes of 4 m2
    40.0

    Two polygons that carry their own thickness, 1 m and 3 m:

    >>> def scar(x0, h):
    ...     ring = [(x0, 1), (x0 + 2, 1), (x0 + 2, 3), (x0, 3), (x0, 1)]
    ...     return {"type": "Feature", "properties": {"h": h},
    ...             "geometry": {"type": "Polygon", "coordinates": [ring]}}
    >>> scars = {"type": "FeatureCollection", "features": [scar(1, 1.0), scar(5, 3.0)]}
    >>> release_from_polygon(grid, scars, thickness_attribute="h")  # one node each
    16.0
    """
    where, source = _polygon_source(polygon)
    source = _in_grid_crs(grid, source, where)
    if (thickness is None) == (thickness_attribute is None):
        raise ValueError(
            "release_from_polygon needs either a thickness or a thickness_attribute "
            f"(got thickness={thickness!r}, thickness_attribute={thickness_attribute!r})"
        )
    if thickness_attribute is None:
        inside = nodes_in_polygon(grid, source, holes=holes)
    else:
        inside, thickness = _thickness_of_features(grid, source, thickness_attribute, where)
    if not np.any(inside & (grid.status_at_node == NodeStatus.CORE)):
        extent = (
            float(grid.x_of_node.min()),
            float(grid.y_of_node.min()),
            float(grid.x_of_node.max()),
            float(grid.y_of_node.max()),
        )
        raise ValueError(
            f"{where} contains no core node of the grid (grid nodes span "
            f"x, y = {extent[0]:g}..{extent[2]:g}, {extent[1]:g}..{extent[3]:g}); "
            "is the polygon in the DEM's coordinate reference system?"
        )
    return release_where(grid, inside, thickness, thickness_is, add, reference_slope)


def _polygon_source(polygon):
    """A name for messages, and the polygon with a file read and a shape unwrapped."""
    if isinstance(polygon, (str, os.PathLike)):
        return f"the release polygon {str(polygon)!r}", read_vector_file(polygon)
    return "the release polygon", getattr(polygon, "__geo_interface__", polygon)


def _in_grid_crs(grid, polygon, where):
    """The polygon in the grid's CRS (see :func:`~landlab_granularflow.io.vector.in_crs`)."""
    reference = georeference_of(grid)
    return in_crs(polygon, reference.crs, extent=reference.extent, where=where, of="the DEM")


def _thickness_of_features(grid, polygon, attribute, where):
    """Nodes inside the polygons and the thickness (m) each polygon's ``attribute`` gives."""
    if not isinstance(polygon, Mapping):
        raise ValueError(
            f"thickness_attribute={attribute!r} needs polygons with attributes (GeoJSON "
            "features or a shapefile), not a list of vertices"
        )
    inside = np.zeros(grid.number_of_nodes, dtype=bool)
    thickness = np.zeros(grid.number_of_nodes)
    for index, (geometry, properties) in enumerate(features_of(polygon)):
        properties = properties or {}
        value = properties.get(attribute)
        if attribute not in properties:
            raise ValueError(
                f"{where}: polygon {index} has no attribute {attribute!r} "
                f"(its attributes: {sorted(properties)})"
            )
        number = isinstance(value, int | float) and not isinstance(value, bool)
        if not (number and np.isfinite(value) and value >= 0.0):
            raise ValueError(
                f"{where}: polygon {index} has {attribute} = {value!r}; it must be a "
                "thickness in m, a finite number >= 0"
            )
        area = nodes_in_polygon(grid, geometry)
        shared = np.count_nonzero(area & inside)
        if shared:
            raise ValueError(
                f"{where}: polygon {index} overlaps an earlier polygon at {shared} node(s); "
                f"polygons with their own {attribute} must not overlap"
            )
        inside |= area
        thickness[area] = value
    return inside, thickness


def _polygons(polygon, holes):
    """The polygons of ``polygon`` as lists of rings, outer ring first (arrays (n, 2))."""
    if isinstance(polygon, (str, os.PathLike)):
        polygon = read_vector_file(polygon)
    if hasattr(polygon, "__geo_interface__"):
        polygon = polygon.__geo_interface__
    if isinstance(polygon, Mapping):
        if len(holes):
            raise ValueError("holes= is for a polygon given as vertices; GeoJSON carries its own")
        return [[_ring(ring) for ring in rings] for rings in _geojson_polygons(polygon)]
    return [[_ring(polygon), *(_ring(ring) for ring in holes)]]


def _geojson_polygons(geojson):
    """Lists of rings (coordinate lists) of every polygon in a GeoJSON object."""
    polygons = []
    for geometry in geometries_of(geojson):
        kind = geometry.get("type")
        if kind == "Polygon":
            polygons.append(geometry["coordinates"])
        elif kind == "MultiPolygon":
            polygons.extend(geometry["coordinates"])
        else:
            raise ValueError(
                f"a release area must be a GeoJSON Polygon or MultiPolygon (or a Feature or "
                f"FeatureCollection of them), not {kind!r}"
            )
    return polygons


def _ring(vertices):
    ring = np.asarray(vertices, dtype=float)
    if ring.ndim != 2 or ring.shape[1] < 2 or len(ring) < 3:
        raise ValueError(
            "a polygon ring must be a sequence of at least 3 (x, y) vertices "
            f"(got shape {ring.shape})"
        )
    return ring[:, :2]
