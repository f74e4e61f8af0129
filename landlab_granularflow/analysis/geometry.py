"""A path as a polyline, and the path coordinates (s, l) of points around it.

The path-based analysis of avalanche simulations (Fischer 2013; Fischer et
al. 2015) describes a run in a coordinate system that follows a path down
the slope: ``s``, the horizontal distance along the path from its start,
and ``l``, the horizontal distance across it. Here every point is mapped
onto the nearest point of the polyline:

* ``s`` is the length of the polyline from its first vertex to that
  nearest point, m;
* ``l`` is the distance from the point to the polyline, m, positive to the
  left of the path (looking from its start towards its end), negative to
  the right.

Points whose nearest point of the polyline is an end vertex and that lie
beyond it (before the start, after the end) are mapped onto the first or
the last segment extended: their ``s`` is negative or greater than the
path's length, their ``l`` the distance to the extended segment. Points
that are equally near two parts of the path (on the inside of a tight
bend) take the part nearer the start.
"""

import os
from collections.abc import Mapping
from dataclasses import dataclass
from dataclasses import field

import numpy as np

from ..io.vector import crs_of
from ..io.vector import geometries_of
from ..io.vector import in_crs
from ..io.vector import read_vector_file


@dataclass(frozen=True, eq=False)
class Polyline:
    """A path: vertices in order from its start, in the coordinates of a grid.

    Attributes
    ----------
    vertices : ndarray of float, shape (n, 2)
        ``(x, y)`` of the vertices, m; consecutive vertices differ.
    crs : str or None
        The CRS the path's file names, None if unknown.

    Examples
    --------
    >>> path = Polyline(np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 10.0]]))
    >>> path.length, path.vertex_s.tolist()
    (11.0, [0.0, 5.0, 11.0])
    >>> [v.tolist() for v in path.point_at([2.5, 8.0])]
    [[1.5, 3.0], [2.0, 7.0]]
    """

    vertices: np.ndarray
    crs: str | None = None
    vertex_s: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        vertices = np.array(self.vertices, dtype=float)
        if vertices.ndim != 2 or vertices.shape[1] < 2 or not np.all(np.isfinite(vertices)):
            raise ValueError(
                f"a path must be a sequence of finite (x, y) vertices (got shape {vertices.shape})"
            )
        vertices = vertices[:, :2]
        # Repeated vertices (common in digitised lines) would make segments of no direction.
        keep = np.concatenate(([True], np.any(np.diff(vertices, axis=0) != 0.0, axis=1)))
        vertices = vertices[keep]
        if len(vertices) < 2:
            raise ValueError("a path needs at least two distinct vertices")
        lengths = np.hypot(*np.diff(vertices, axis=0).T)
        object.__setattr__(self, "vertices", vertices)
        object.__setattr__(self, "vertex_s", np.concatenate(([0.0], np.cumsum(lengths))))

    def in_crs(self, target, *, extent=None, of="the run"):
        """The path in the CRS ``target``, reprojected where it is in another
        (see :func:`~landlab_granularflow.io.vector.in_crs`, which warns)."""
        line = {"type": "LineString", "coordinates": self.vertices.tolist()}
        if self.crs is not None:
            line["crs"] = {"type": "name", "properties": {"name": self.crs}}
        moved = in_crs(line, target, extent=extent, where="the path", of=of)
        return self if moved is line else Polyline(moved["coordinates"], crs=target)

    @property
    def length(self):
        """Length of the path, m."""
        return float(self.vertex_s[-1])

    def point_at(self, s):
        """``(x, y)`` of the points at distances ``s`` along the path, m (clipped to its ends)."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        x = np.interp(s, self.vertex_s, self.vertices[:, 0])
        y = np.interp(s, self.vertex_s, self.vertices[:, 1])
        return x, y

    def coordinates_of(self, x, y):
        """Path coordinates ``(s, l)`` of points, m (see the module docstring).

        Parameters
        ----------
        x, y : array_like of float
            The points, m, in the path's coordinates; any shape.

        Returns
        -------
        s, l : ndarray of float
            Same shape as ``x``.

        Examples
        --------
        An L-shaped path, east then north:

        >>> path = Polyline([(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)])
        >>> s, l = path.coordinates_of([4.0, 12.0, 9.0, -3.0], [1.0, 5.0, 4.0, -2.0])
        >>> s.tolist(), l.tolist()
        ([4.0, 15.0, 14.0, -3.0], [1.0, -2.0, 1.0, -2.0])
        """
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        points = np.column_stack((x.ravel(), y.ravel()))
        starts = self.vertices[:-1]
        steps = np.diff(self.vertices, axis=0)
        lengths = np.diff(self.vertex_s)
        units = steps / lengths[:, np.newaxis]
        best = np.full(len(points), np.inf)
        segment = np.zeros(len(points), dtype=int)
        along = np.zeros(len(points))
        # One segment at a time: memory grows with the points, not points x segments.
        for k, (start, unit, length) in enumerate(zip(starts, units, lengths, strict=True)):
            offset = points - start
            t = offset @ unit
            foot = np.clip(t, 0.0, length)
            distance = np.hypot(*(offset - foot[:, np.newaxis] * unit).T)
            nearer = distance < best
            best[nearer], segment[nearer], along[nearer] = distance[nearer], k, t[nearer]
        last = len(lengths) - 1
        beyond = ((segment == 0) & (along < 0.0)) | ((segment == last) & (along > lengths[last]))
        foot = np.where(beyond, along, np.clip(along, 0.0, lengths[segment]))
        s = self.vertex_s[segment] + foot
        offset = points - starts[segment]
        across = units[segment, 0] * offset[:, 1] - units[segment, 1] * offset[:, 0]
        tangent = self._tangent(segment, foot, lengths, units)
        side = np.sign(tangent[:, 0] * (offset[:, 1] - foot * units[segment, 1])
                       - tangent[:, 1] * (offset[:, 0] - foot * units[segment, 0]))  # fmt: skip
        l_coordinate = np.where(beyond, across, side * best)
        return s.reshape(x.shape), l_coordinate.reshape(x.shape)

    @staticmethod
    def _tangent(segment, foot, lengths, units):
        """Direction of the path at each nearest point: at a vertex, the mean of its two
        segments, so that the side of a point beyond a bend is that of the bend's outside."""
        last = len(lengths) - 1
        tangent = units[segment].copy()
        at_start = (foot <= 0.0) & (segment > 0)
        at_end = (foot >= lengths[segment]) & (segment < last)
        tangent[at_start] += units[segment[at_start] - 1]
        tangent[at_end] += units[segment[at_end] + 1]
        return tangent


def read_path(path):
    """A :class:`Polyline` from vertices, GeoJSON, a shapefile or a GeoJSON file.

    Parameters
    ----------
    path : Polyline, sequence of (x, y), mapping, str or os.PathLike
        The path, from its start (top) to its end, one of:

        * a :class:`Polyline` (returned as it is);
        * a sequence of ``(x, y)`` vertices, m;
        * a GeoJSON ``LineString`` (or a ``Feature`` or ``FeatureCollection``
          holding exactly one), or an object with ``__geo_interface__``;
        * the path of a GeoJSON file or a shapefile with one line; a CRS
          the file names (GeoJSON ``"crs"`` member, shapefile ``.prj``) is
          kept in :attr:`Polyline.crs`.

    Returns
    -------
    Polyline

    Examples
    --------
    >>> line = {"type": "Feature", "properties": {},
    ...         "geometry": {"type": "LineString", "coordinates": [[0, 0], [0, 5]]}}
    >>> read_path(line).length
    5.0
    >>> read_path({"type": "Point", "coordinates": [0, 0]})
    Traceback (most recent call last):
    ...
    ValueError: a path must be one GeoJSON LineString (found Point)
    """
    if isinstance(path, Polyline):
        return path
    if isinstance(path, (str, os.PathLike)):
        path = read_vector_file(path)
    if hasattr(path, "__geo_interface__"):
        path = path.__geo_interface__
    if not isinstance(path, Mapping):
        return Polyline(path)
    lines = geometries_of(path)
    kinds = [geometry.get("type") for geometry in lines]
    if kinds == ["MultiLineString"] and len(lines[0]["coordinates"]) == 1:
        return Polyline(lines[0]["coordinates"][0], crs_of(path))
    if kinds != ["LineString"]:
        found = ", ".join(map(str, kinds)) or "nothing"
        raise ValueError(f"a path must be one GeoJSON LineString (found {found})")
    return Polyline(lines[0]["coordinates"], crs_of(path))
