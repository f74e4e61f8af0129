r"""Release areas: where the material starts and how thick it is.

Every function here writes the at-node field ``granular_flow__depth`` (created
if missing) that :class:`~landlab_granularflow.ShallowGranularFlow` reads,
sets **core nodes only**, and returns the released volume, m^3.

**Thickness convention.** ``granular_flow__depth`` is the thickness measured
normal to the bed, :math:`h`. Field data often give the vertical thickness
:math:`H` instead (a difference of two DEMs, for instance). The keyword
``thickness_is`` says which one a function receives:

* ``"bed_normal"``: stored as given, :math:`h`;
* ``"vertical"``: converted, :math:`h = H \cos\theta`.

:math:`\cos\theta` is the cosine of the bed slope that the component itself
uses (:func:`slope_cosine`): from the DEM through
:func:`landlab_granularflow.terrain.dem_terrain`, closed nodes left out of
the differences, or, with ``reference_slope=theta``, the inclination of the
reference plane. The released volume is
:math:`\sum h / \cos\theta \; \Delta x \Delta y` over the core nodes (the
vertical thickness times the horizontal cell area), which is what
:attr:`ShallowGranularFlow.total_volume` reports for the same grid; in
reference-plane mode the component's volume is :math:`\sum h\,\Delta x \Delta y`
with distances along the plane, and so is the one returned here.

A polygon release takes one thickness for the whole area, or each polygon's
own from one of its attributes (``thickness_attribute``, as published
release shapefiles carry it); a polygon whose file names a CRS other than
the DEM's is refused.

Three keywords are shared by all functions and described once, in
:func:`place_release`: ``thickness_is``, ``add`` (add to the depth already on
the grid instead of replacing it) and ``reference_slope``.

Examples
--------
A 2 m vertical slab on a plane inclined at 45 degrees is
:math:`2 \cos 45^\circ` thick normal to the bed:

>>> import numpy as np
>>> from landlab import RasterModelGrid
>>> grid = RasterModelGrid((5, 6), xy_spacing=2.0)
>>> _ = grid.add_field("topographic__elevation", -grid.x_of_node, at="node")
>>> volume = release_from_mask(grid, grid.x_of_node < 5.0, 2.0, thickness_is="vertical")
>>> round(volume, 9)  # 6 core nodes, 2 m x 4 m2
48.0
>>> round(float(grid.at_node["granular_flow__depth"][7]), 6)
1.414214
"""

import os
import warnings
from collections.abc import Mapping

import numpy as np
from landlab import NodeStatus
from matplotlib.path import Path as _MplPath

from . import terrain as _terrain
from .io.dem import Raster
from .io.dem import read_raster
from .io.georeference import georeference_of
from .io.georeference import same_crs
from .io.vector import crs_of
from .io.vector import features_of
from .io.vector import geometries_of
from .io.vector import read_vector_file
from .validate import angle_in_degrees

#: The values ``thickness_is`` accepts.
THICKNESS_CONVENTIONS = ("bed_normal", "vertical")
#: Name of the field the releases are written to (bed-normal thickness, m).
DEPTH_FIELD = "granular_flow__depth"
#: Fields read by :func:`release_from_landslide_probability`.
PROBABILITY_FIELD = "landslide__probability_of_failure"
SOIL_THICKNESS_FIELD = "soil__thickness"


def slope_cosine(grid, *, reference_slope=None):
    """Cosine of the angle between the bed normal and the vertical, at nodes.

    Parameters
    ----------
    grid : RasterModelGrid
        Grid with ``topographic__elevation`` (m).
    reference_slope : float, optional
        Inclination of the reference plane, degrees; if given the result is
        ``cos(reference_slope)`` everywhere (the small bed above the plane
        is ignored).

    Returns
    -------
    ndarray of float, shape (n_nodes,)
        ``1 / sqrt(1 + |grad z|^2)``, computed as
        :class:`~landlab_granularflow.ShallowGranularFlow` computes it in DEM
        mode: central differences, one-sided next to closed nodes, which never
        enter a difference; looped boundary nodes stand for the cells on the
        opposite edge.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 4))
    >>> _ = grid.add_field("topographic__elevation", 0.75 * grid.y_of_node, at="node")
    >>> slope_cosine(grid).round(12).tolist()[:4]
    [0.8, 0.8, 0.8, 0.8]
    >>> round(float(slope_cosine(grid, reference_slope=60.0)[0]), 12)
    0.5
    """
    if reference_slope is not None:
        theta = np.radians(float(angle_in_degrees(reference_slope, "reference_slope")))
        return np.full(grid.number_of_nodes, np.cos(theta))
    kind = _terrain.node_kinds(grid)
    elevation = np.asarray(grid.at_node["topographic__elevation"], dtype=float)
    bed = _terrain.periodic_bed(elevation.reshape(grid.shape), kind)
    # The cosine does not depend on gravity; any positive value will do.
    return _terrain.dem_terrain(bed, kind, grid.dx, grid.dy, 1.0).cosine


def place_release(grid, thickness, *, thickness_is="bed_normal", add=False, reference_slope=None):
    """Write a release thickness into ``granular_flow__depth``; return its volume.

    Parameters
    ----------
    grid : RasterModelGrid
        Grid with ``topographic__elevation`` (m).
    thickness : float, str or array_like of float
        Thickness at nodes, m (>= 0): a number, the name of an at-node field
        or an array of shape ``(n_nodes,)`` or ``grid.shape`` (row 0 south).
        Only core nodes are released; other nodes may hold anything.
    thickness_is : {"bed_normal", "vertical"}, optional
        Whether ``thickness`` is measured normal to the bed (stored as is)
        or vertically (multiplied by :func:`slope_cosine`).
    add : bool, optional
        If True, add the release to the depth already on the grid;
        otherwise replace the whole field (nodes outside the release become 0).
    reference_slope : float, optional
        Inclination (degrees) of the reference plane when the component runs
        in reference-plane mode; None for DEM mode.

    Returns
    -------
    float
        Volume of this release, m^3: the vertical thickness times the
        horizontal cell area, summed over core nodes (in reference-plane
        mode, the bed-normal thickness times the cell area in the plane).

    Raises
    ------
    ValueError
        If ``thickness_is`` is not one of :data:`THICKNESS_CONVENTIONS`, or
        the thickness is negative, not finite or of the wrong size.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 4), xy_spacing=10.0)
    >>> _ = grid.add_zeros("topographic__elevation", at="node")
    >>> place_release(grid, 1.5)
    300.0
    >>> place_release(grid, 0.5, add=True)
    100.0
    >>> grid.at_node["granular_flow__depth"].reshape(grid.shape)[1].tolist()
    [0.0, 2.0, 2.0, 0.0]
    """
    if thickness_is not in THICKNESS_CONVENTIONS:
        raise ValueError(
            f"thickness_is must be one of {THICKNESS_CONVENTIONS} (got {thickness_is!r})"
        )
    core = grid.status_at_node == NodeStatus.CORE
    values = np.where(core, _at_nodes(grid, thickness, "thickness"), 0.0)
    bad = ~(np.isfinite(values) & (values >= 0.0))
    if np.any(bad):
        node = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"thickness must be finite and >= 0 m at the released nodes "
            f"(node {node}: {float(values[node])!r})"
        )
    cosine = slope_cosine(grid, reference_slope=reference_slope)
    released = values * cosine if thickness_is == "vertical" else values
    if DEPTH_FIELD not in grid.at_node:
        grid.add_zeros(DEPTH_FIELD, at="node", units="m")
    depth = grid.at_node[DEPTH_FIELD]
    if add:
        depth += released
    else:
        depth[:] = released
    # The component's vertical thickness is h / cos(theta) in DEM mode, h on a reference plane.
    vertical = released[core] / cosine[core] if reference_slope is None else released[core]
    return float(np.sum(vertical) * grid.dx * grid.dy)


def release_from_mask(
    grid, mask, thickness, *, thickness_is="bed_normal", add=False, reference_slope=None
):
    """Release a thickness where a mask is true.

    Parameters
    ----------
    grid : RasterModelGrid
        Grid with ``topographic__elevation`` (m).
    mask : str or array_like
        Nodes to release: a boolean (or 0/1) array of shape ``(n_nodes,)``
        or ``grid.shape``, or the name of such an at-node field.
    thickness : float, str or array_like of float
        Thickness, m, as for :func:`place_release`; read only where ``mask``
        is true.
    thickness_is, add, reference_slope
        See :func:`place_release` (``thickness_is`` defaults to ``"bed_normal"``).

    Returns
    -------
    float
        Volume released under the mask, m^3.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((4, 4))
    >>> _ = grid.add_zeros("topographic__elevation", at="node")
    >>> release_from_mask(grid, grid.y_of_node > 1.5, 3.0)  # 2 core nodes
    6.0
    """
    selected = _at_nodes(grid, mask, "mask")
    if not np.all(np.isfinite(selected)):
        raise ValueError("mask must hold only true/false (or 0/1) values, found NaN or inf")
    return _release_where(grid, selected != 0, thickness, thickness_is, add, reference_slope)


def release_from_raster(
    grid,
    raster,
    *,
    thickness_is="bed_normal",
    add=False,
    reference_slope=None,
    fmt=None,
    variable=None,
    band=1,
    nodata_value=None,
):
    """Release the thickness of a raster file, a ``Raster`` or an array.

    Parameters
    ----------
    grid : RasterModelGrid
        Grid with ``topographic__elevation`` (m).
    raster : str, os.PathLike, Raster or array_like of float
        Thickness, m: a raster file in any DEM format of
        :func:`~landlab_granularflow.io.read_raster`, a ``Raster``, or an
        array in Landlab order (shape ``grid.shape`` with row 0 south, or
        ``(n_nodes,)``). A file or ``Raster`` must have the grid's shape,
        spacing and lower-left node. NoData and NaN cells release nothing.
    fmt, variable, band, nodata_value
        As for :func:`~landlab_granularflow.io.read_raster` (files only).
    thickness_is, add, reference_slope
        See :func:`place_release` (``thickness_is`` defaults to ``"bed_normal"``).

    Returns
    -------
    float
        Volume of the thickness map on the core nodes, m^3.

    Raises
    ------
    ValueError
        If the raster's geometry differs from the grid's.

    Warns
    -----
    UserWarning
        If the raster and the grid both have a CRS and the two strings differ.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 4), xy_spacing=5.0)
    >>> _ = grid.add_zeros("topographic__elevation", at="node")
    >>> thickness = np.full(grid.shape, np.nan)
    >>> thickness[1, 1] = 2.0
    >>> release_from_raster(grid, thickness)
    50.0
    """
    if isinstance(raster, (str, os.PathLike)):
        where = f"thickness raster {str(raster)!r}"
        raster = read_raster(
            raster, fmt=fmt, variable=variable, band=band, nodata_value=nodata_value
        )
    else:
        where = "thickness raster"
    if isinstance(raster, Raster):
        grid_crs = georeference_of(grid).crs
        if raster.crs and grid_crs and raster.crs != grid_crs:
            warnings.warn(
                f"{where} has the CRS {raster.crs!r}, the grid {grid_crs!r}; "
                "the raster is used as it is, without reprojection",
                UserWarning,
                stacklevel=2,
            )
        values = raster.at_nodes_of(grid, what=where)
    else:
        values = _at_nodes(grid, raster, "thickness raster")
    return place_release(
        grid,
        np.nan_to_num(values, nan=0.0),
        thickness_is=thickness_is,
        add=add,
        reference_slope=reference_slope,
    )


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
        member) and the grid name a CRS, they must be the same.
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
        CRS), the polygon's and the grid's CRS differ, not exactly one of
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
    _check_crs(grid, source, where)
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
    return _release_where(grid, inside, thickness, thickness_is, add, reference_slope)


def _polygon_source(polygon):
    """A name for messages, and the polygon with a file read and a shape unwrapped."""
    if isinstance(polygon, (str, os.PathLike)):
        return f"the release polygon {str(polygon)!r}", read_vector_file(polygon)
    return "the release polygon", getattr(polygon, "__geo_interface__", polygon)


def _check_crs(grid, polygon, where):
    """Raise a ValueError if the polygon and the grid name different CRSs."""
    polygon_crs = crs_of(polygon)
    grid_crs = georeference_of(grid).crs
    if polygon_crs and grid_crs and not same_crs(polygon_crs, grid_crs):
        raise ValueError(
            f"{where} is in the CRS {polygon_crs!r}, the DEM in {grid_crs!r}; "
            "reproject the polygon to the DEM's CRS"
        )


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


def release_from_landslide_probability(
    grid,
    *,
    threshold=0.5,
    thickness=SOIL_THICKNESS_FIELD,
    thickness_is="bed_normal",
    add=False,
    reference_slope=None,
):
    """Release the soil where Landlab's ``LandslideProbability`` predicts failure.

    Nodes whose ``landslide__probability_of_failure`` (written by
    :meth:`landlab.components.LandslideProbability.calculate_landslide_probability`)
    is at least ``threshold`` release their soil.

    The soil thickness is taken as **bed-normal** by default:
    ``LandslideProbability`` documents ``soil__thickness`` only as "soil depth
    to restrictive layer", but its infinite-slope factor of safety,
    ``C / (h_s rho g sin(theta)) + cos(theta) tan(phi) (1 - 0.5 w) / sin(theta)``,
    is the standard form (Pack et al. 1998, SINMAP) in which ``h_s`` is the
    thickness perpendicular to the slope. Pass ``thickness_is="vertical"``
    for soil thicknesses measured vertically.

    Parameters
    ----------
    grid : RasterModelGrid
        Grid with ``topographic__elevation`` (m) and
        ``landslide__probability_of_failure``.
    threshold : float, optional
        Smallest probability of failure that releases, in (0, 1].
    thickness : float, str or array_like of float, optional
        Released thickness, m; by default the ``soil__thickness`` field.
    thickness_is, add, reference_slope
        See :func:`place_release` (``thickness_is`` defaults to ``"bed_normal"``).

    Returns
    -------
    float
        Volume of the failed soil, m^3 (0.0 if no node reaches the threshold).

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 4), xy_spacing=10.0)
    >>> _ = grid.add_zeros("topographic__elevation", at="node")
    >>> _ = grid.add_full("soil__thickness", 1.2, at="node")
    >>> _ = grid.add_field("landslide__probability_of_failure", grid.x_of_node / 30.0, at="node")
    >>> release_from_landslide_probability(grid, threshold=0.6)  # the node at x = 20 m
    120.0
    """
    threshold = float(threshold)
    if not 0.0 < threshold <= 1.0:
        raise ValueError(f"threshold must be a probability in (0, 1] (got {threshold!r})")
    if PROBABILITY_FIELD not in grid.at_node:
        raise ValueError(
            f"the grid has no at-node field {PROBABILITY_FIELD!r}; run "
            "LandslideProbability(grid).calculate_landslide_probability() first"
        )
    failing = grid.at_node[PROBABILITY_FIELD] >= threshold
    return _release_where(grid, failing, thickness, thickness_is, add, reference_slope)


def _release_where(grid, mask, thickness, thickness_is, add, reference_slope):
    """:func:`place_release` of ``thickness`` where the node mask ``mask`` is true."""
    values = np.where(mask, _at_nodes(grid, thickness, "thickness"), 0.0)
    return place_release(
        grid, values, thickness_is=thickness_is, add=add, reference_slope=reference_slope
    )


def _at_nodes(grid, value, what):
    """``value`` (number, at-node field name or node array) as a float node array (a copy)."""
    if isinstance(value, str):
        if value not in grid.at_node:
            raise ValueError(f"{what}: the grid has no at-node field {value!r}")
        value = grid.at_node[value]
    elif np.ndim(value) == 0:
        value = np.full(grid.number_of_nodes, value)
    elif np.shape(value) not in ((grid.number_of_nodes,), grid.shape):
        raise ValueError(
            f"{what} must be a number, an at-node field name or an array of shape "
            f"({grid.number_of_nodes},) or {grid.shape} (got shape {np.shape(value)})"
        )
    return np.array(value, dtype=float).ravel()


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
