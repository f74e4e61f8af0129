"""Read vector geometries (release areas, observed footprints, paths) from GeoJSON and shapefiles.

:func:`read_vector_file` turns a GeoJSON file or a shapefile into one
GeoJSON object (a shapefile's attributes become the ``properties`` of its
features); :func:`geometries_of` lists the geometries of any GeoJSON
object, :func:`features_of` its features with their properties, and
:func:`crs_of` tells the coordinate reference system (CRS) a file names, if
any. Nothing is reprojected: the coordinates are
used as the grid's, and a CRS that differs from the grid's is an error for
the callers that check it.
"""

import json
import warnings
from collections.abc import Mapping
from pathlib import Path

from .georeference import same_crs
from .georeference import short_crs

#: File suffixes :func:`read_vector_file` reads.
VECTOR_SUFFIXES = (".geojson", ".json", ".shp")
#: Prefix of the OGC URN of an EPSG code, as GeoJSON 2008 writes it.
_EPSG_URN = "URN:OGC:DEF:CRS:EPSG:"


def read_vector_file(path):
    """Every shape of a GeoJSON file or a shapefile, as a GeoJSON ``FeatureCollection``.

    Parameters
    ----------
    path : str or os.PathLike
        A GeoJSON file (``.geojson``, ``.json``) or a shapefile (``.shp``,
        read with ``pyshp``).

    Returns
    -------
    dict
        A GeoJSON object: the file's own for a GeoJSON file; for a
        shapefile a ``FeatureCollection`` of its shapes, each a ``Feature``
        whose ``properties`` are the shape's attributes (its record in the
        ``.dbf`` file), with the WKT of its ``.prj`` file (where there is
        one) as a named ``"crs"`` member.

    Raises
    ------
    ValueError
        If the file is missing or of another format.

    Examples
    --------
    >>> import json, tempfile
    >>> from pathlib import Path
    >>> line = {"type": "LineString", "coordinates": [[0.0, 0.0], [3.0, 4.0]]}
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = Path(folder) / "path.geojson"
    ...     _ = path.write_text(json.dumps(line))
    ...     read_vector_file(path)["coordinates"]
    [[0.0, 0.0], [3.0, 4.0]]
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"vector file not found: {str(path)!r}")
    suffix = path.suffix.lower()
    if suffix in (".geojson", ".json"):
        try:
            return json.loads(path.read_text())
        except json.JSONDecodeError as error:
            raise ValueError(f"{str(path)!r} is not a GeoJSON file: {error}") from error
    if suffix == ".shp":
        import shapefile

        with shapefile.Reader(str(path)) as shapes:
            features = [record.__geo_interface__ for record in shapes.shapeRecords()]
        collection = {"type": "FeatureCollection", "features": features}
        projection = path.with_suffix(".prj")
        if projection.is_file() and projection.read_text().strip():
            name = projection.read_text().strip()
            collection["crs"] = {"type": "name", "properties": {"name": name}}
        return collection
    raise ValueError(
        f"cannot read geometries from {str(path)!r}: use a GeoJSON (.geojson, .json) "
        "or a shapefile (.shp)"
    )


def geometries_of(geojson):
    """The geometries of a GeoJSON object, ``Feature`` and ``FeatureCollection`` unpacked.

    Parameters
    ----------
    geojson : mapping
        A GeoJSON geometry, ``Feature`` or ``FeatureCollection``.

    Returns
    -------
    list of mapping
        Geometries with ``"type"`` and ``"coordinates"``, in file order.

    Examples
    --------
    >>> point = {"type": "Point", "coordinates": [1.0, 2.0]}
    >>> collection = {"type": "FeatureCollection", "features": [
    ...     {"type": "Feature", "geometry": point, "properties": {}}]}
    >>> geometries_of(collection) == [point]
    True
    """
    return [geometry for geometry, _ in features_of(geojson)]


def features_of(geojson):
    """The geometries of a GeoJSON object with the properties of their features.

    ``geojson`` is as for :func:`geometries_of`.

    Returns
    -------
    list of (mapping, mapping or None)
        ``(geometry, properties)`` in file order; the properties are None
        for a bare geometry (and for a feature without any).

    Examples
    --------
    >>> point = {"type": "Point", "coordinates": [1.0, 2.0]}
    >>> features_of({"type": "Feature", "geometry": point, "properties": {"h": 2.0}})
    [({'type': 'Point', 'coordinates': [1.0, 2.0]}, {'h': 2.0})]
    >>> features_of(point)[0][1] is None
    True
    """
    if not isinstance(geojson, Mapping):
        raise ValueError(f"a GeoJSON object must be a mapping (got {type(geojson).__name__})")
    kind = geojson.get("type")
    if kind == "FeatureCollection":
        return [pair for feature in geojson["features"] for pair in features_of(feature)]
    if kind == "Feature":
        properties = geojson.get("properties")
        return [(geometry, properties) for geometry in geometries_of(geojson["geometry"])]
    return [(geojson, None)]


def crs_of(geojson):
    """The CRS a GeoJSON object names in its ``"crs"`` member, or None.

    RFC 7946 GeoJSON is always in longitude and latitude and has no
    ``"crs"`` member; files exported from a GIS in a projected CRS often
    keep the member of the 2008 specification, and :func:`read_vector_file`
    puts a shapefile's ``.prj`` there.

    Returns
    -------
    str or None
        ``"EPSG:<code>"`` for an EPSG URN or code, else the name as given
        (a WKT for a shapefile).

    Examples
    --------
    >>> crs_of({"type": "FeatureCollection", "features": [],
    ...         "crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::2056"}}})
    'EPSG:2056'
    >>> crs_of({"type": "Point", "coordinates": [0.0, 0.0]}) is None
    True
    """
    member = geojson.get("crs") if isinstance(geojson, Mapping) else None
    if not isinstance(member, Mapping):
        return None
    properties = member.get("properties") or {}
    if member.get("type") == "EPSG" and "code" in properties:
        return f"EPSG:{properties['code']}"
    name = str(properties.get("name", "")).strip()
    if name.upper().startswith(_EPSG_URN):
        # "urn:ogc:def:crs:EPSG::2056" or "urn:ogc:def:crs:EPSG:9.9:2056": the code comes last.
        return f"EPSG:{name.rsplit(':', 1)[-1]}"
    return name or None


class ReprojectedWarning(UserWarning):
    """An input was reprojected to the CRS of the data it is used with (see :func:`in_crs`)."""


def in_crs(geojson, target, *, extent=None, where="the polygon", of="the DEM"):
    """``geojson`` in the CRS ``target``: reprojected, with a warning, where it names another.

    Returned as it is where it names no CRS (it is taken to be in
    ``target``), where ``target`` is None, or where the two are the same
    (:func:`~landlab_granularflow.io.georeference.same_crs` over
    ``extent``); otherwise :func:`reprojected`, with a warning that names
    both CRSs.

    Parameters
    ----------
    geojson : mapping
        A GeoJSON object, its CRS in a ``"crs"`` member (see :func:`crs_of`).
    target : str or None
        The CRS it must be in.
    extent : tuple of float, optional
        ``(x_min, y_min, x_max, y_max)`` in ``target``'s coordinates: where
        positions must agree for the CRSs to be the same.
    where, of : str
        What the object and ``target`` belong to, for the warning.
    """
    source = crs_of(geojson)
    if not source or not target or same_crs(target, source, extent=extent):
        return geojson
    warnings.warn(
        f"{where} is in the CRS {short_crs(source)}, {of} in {short_crs(target)}: "
        f"reprojected to {of}'s CRS",
        ReprojectedWarning,
        stacklevel=3,
    )
    return reprojected(geojson, source, target)


def reprojected(geojson, source, target):
    """``geojson`` with every coordinate moved from the CRS ``source`` to ``target``.

    Vertices are transformed one by one with ``pyproj`` (``always_xy``:
    x or longitude first, as GeoJSON has them); edges between them stay
    straight, which is exact for a transformation between two projected
    CRSs only to the extent that it is affine over one edge (to well within a
    cell for the polygons of a DEM). Properties are kept; the ``"crs"``
    member names ``target``.

    Parameters
    ----------
    geojson : mapping
        A GeoJSON geometry, feature or feature collection.
    source, target : str
        CRS strings that ``pyproj.CRS.from_user_input`` reads.

    Returns
    -------
    dict

    Examples
    --------
    >>> point = {"type": "Point", "coordinates": [2600000.0, 1200000.0]}  # Bern, LV95
    >>> moved = reprojected(point, "EPSG:2056", "EPSG:4326")
    >>> [round(value, 3) for value in moved["coordinates"]], crs_of(moved)
    ([7.439, 46.951], 'EPSG:4326')
    >>> back = reprojected(moved, "EPSG:4326", "EPSG:2056")["coordinates"]
    >>> bool(abs(back[0] - 2600000.0) < 0.01 and abs(back[1] - 1200000.0) < 0.01)  # m
    True
    """
    import pyproj

    transform = pyproj.Transformer.from_crs(source, target, always_xy=True).transform

    def moved(coordinates):
        if coordinates and isinstance(coordinates[0], int | float):
            return list(transform(*coordinates[:2])) + list(coordinates[2:])
        return [moved(part) for part in coordinates]

    def copy(item):
        if isinstance(item, list):  # the features of a collection, or its geometries
            return [copy(part) for part in item]
        if not isinstance(item, Mapping):
            return item
        out = {key: copy(value) for key, value in item.items() if key not in ("crs", "coordinates")}
        if "coordinates" in item:
            out["coordinates"] = moved(item["coordinates"])
        return out

    result = copy(geojson)
    result["crs"] = {"type": "name", "properties": {"name": target}}
    return result
