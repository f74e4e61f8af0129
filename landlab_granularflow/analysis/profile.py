"""A run seen along a path: path coordinates of the nodes, profiles of peak values, runout.

:func:`path_coordinates` gives every node of a run its path coordinates
``(s, l)`` (see :mod:`~landlab_granularflow.analysis.geometry`; Fischer
2013). :func:`path_profile` reduces each map over the cross-sections of the
path, and :func:`runout` finds the farthest node along the path where a map
exceeds a threshold, with the drop height and the runout angle measured
from the top of the release.

The **release** is the set of nodes where the flow was at the start of the
run: those whose ``arrival_time`` is 0 s. Its **top** is the highest of them.

The **domain** of a path is the set of nodes with ``0 <= s <= length``
(they lie beside the path, not beyond its ends) and, given a ``width``,
``|l| <= width / 2``.
"""

from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..io.runfile import RUN_MAPS
from ..io.runfile import open_run
from ..io.runfile import run_georeference
from .geometry import read_path

#: Default runout thresholds, in the units of each map: 1 kPa, 10 cm, 1 m/s.
RUNOUT_THRESHOLDS = {"max_pressure": 1000.0, "max_depth": 0.1, "max_speed": 1.0, "final_depth": 0.1}


class NoRunoutError(ValueError):
    """No node of a path's domain exceeds the runout threshold."""


@dataclass(frozen=True)
class Runout:
    """The runout point of a run along a path, and the runout angle.

    Attributes
    ----------
    variable : str
        The map the threshold applies to.
    threshold : float
        The threshold, in the map's units (``units``).
    units : str
        Units of the map and of the threshold.
    s, x, y, elevation : float
        The runout point: the node of the path's domain farthest along the
        path whose value exceeds the threshold: its distance along the path,
        coordinates and bed elevation, m.
    top_s, top_x, top_y, top_elevation : float
        The top of the release (its highest node), the same way, m; ``top_s``
        is negative for a path that starts below it.
    drop_height : float
        ``top_elevation - elevation``, m.
    travel_distance : float
        ``s - top_s``: horizontal distance along the path from the top of
        the release to the runout point, m.
    runout_angle : float
        ``arctan(drop_height / travel_distance)``, degrees: the angle of
        the line from the top of the release to the runout point, in the
        vertical section along the path.
    """

    variable: str
    threshold: float
    units: str
    s: float
    x: float
    y: float
    elevation: float
    top_s: float
    top_x: float
    top_y: float
    top_elevation: float
    drop_height: float
    travel_distance: float
    runout_angle: float


def path_coordinates(run, path):
    """The path coordinates ``(s, l)`` of every node of a run.

    Parameters
    ----------
    run : xarray.Dataset, str or os.PathLike
        The run, or the path of its NetCDF file.
    path : Polyline, sequence of (x, y), mapping, str or os.PathLike
        The path, from its start; anything :func:`~.geometry.read_path` reads.
        It must lie on the grid (its vertices within the cells of the
        nodes); a path whose file names another CRS than the run's is
        reprojected to the run's, with a warning.

    Returns
    -------
    xarray.Dataset
        ``s`` and ``l`` on ``(y, x)``, m; the attribute ``path_length`` (m).

    Raises
    ------
    ValueError
        For a file that is not a run, a path off the grid or in another CRS.

    Examples
    --------
    >>> from landlab_granularflow.analysis.geometry import Polyline
    >>> ds = xr.Dataset(coords={"x": [0.0, 10.0, 20.0], "y": [0.0, 10.0]},
    ...                 attrs={"grid_dx": 10.0, "grid_dy": 10.0})
    >>> ds = ds.assign({name: (("y", "x"), np.zeros((2, 3)))
    ...                 for name in ("elevation", *RUN_MAPS)})
    >>> ds.attrs.update(grid_x_of_lower_left=0.0, grid_y_of_lower_left=0.0)
    >>> coords = path_coordinates(ds, [(0.0, 0.0), (20.0, 0.0)])
    >>> coords["s"].values.tolist(), coords["l"].values.tolist()
    ([[0.0, 10.0, 20.0], [0.0, 10.0, 20.0]], [[0.0, 0.0, 0.0], [10.0, 10.0, 10.0]])
    """
    return _located(run, path)[2]


def in_domain(coordinates, width=None):
    """Nodes of a path's domain (see the module docstring), from :func:`path_coordinates`.

    Parameters
    ----------
    coordinates : xarray.Dataset
        From :func:`path_coordinates`.
    width : float or None, optional
        Full width of the domain across the path, m; None: no limit.

    Returns
    -------
    ndarray of bool, shape (n_rows, n_cols)
    """
    s, l_coordinate = coordinates["s"].values, coordinates["l"].values
    inside = (s >= 0.0) & (s <= coordinates.attrs["path_length"])
    if width is not None:
        width = float(width)
        if not width > 0.0:
            raise ValueError(f"width must be a positive number of metres or None (got {width!r})")
        inside &= np.abs(l_coordinate) <= 0.5 * width
    return inside


def farthest_node(coordinates, mask, width=None):
    """``(row, column)`` of the node of ``mask`` in the domain farthest along the path.

    Returns
    -------
    tuple of int or None
        None if no node of the domain is in ``mask``.
    """
    candidates = np.asarray(mask, dtype=bool) & in_domain(coordinates, width)
    if not candidates.any():
        return None
    along = np.where(candidates, coordinates["s"].values, -np.inf)
    return tuple(int(i) for i in np.unravel_index(np.argmax(along), along.shape))


def path_profile(run, path, *, width=None, spacing=None):
    """Peak values of a run's maps across the path, along the path.

    The domain of the path (see the module docstring) is cut into
    cross-sections, one per point ``s_k = k * spacing`` (``k = 0, 1, ...``
    up to the end of the path): a node belongs to the point nearest its
    ``s`` (the farther one when it lies halfway). Each map is reduced over
    the nodes of each cross-section.

    Parameters
    ----------
    run : xarray.Dataset, str or os.PathLike
        The run, or the path of its NetCDF file.
    path : Polyline, sequence of (x, y), mapping, str or os.PathLike
        The path (see :func:`path_coordinates`).
    width : float or None, optional
        Full width of the domain across the path, m; None: every node
        beside the path.
    spacing : float or None, optional
        Distance between the points of the profile, m; default the
        smaller node spacing of the grid.

    Returns
    -------
    xarray.Dataset
        On the dimension ``s`` (m), with the coordinates ``x`` and ``y`` of
        the points of the path (m) and the variables:

        * each map of :data:`~landlab_granularflow.io.runfile.RUN_MAPS`
          (``max_depth``, ``max_speed``, ``max_pressure``,
          ``max_momentum_flux``, ``final_depth``: the largest value over
          the cross-section; ``arrival_time``: the earliest), in the map's
          units, NaN for a cross-section without nodes;
        * ``elevation``: the bed elevation on the path (bilinear between
          the nodes), m;
        * ``release``: whether the cross-section holds a node of the
          release; ``release_depth``, where the run recorded ``depth``: the
          largest depth of its first frame in the release, m;
        * ``nodes``: the number of nodes of each cross-section.

    Examples
    --------
    A run on a plane falling to +x, 2 m cells, and a path along its lower row:

    >>> x = np.arange(0.0, 12.0, 2.0)
    >>> ds = xr.Dataset({name: (("y", "x"), np.zeros((2, 6))) for name in RUN_MAPS},
    ...                 coords={"x": x, "y": [0.0, 2.0]})
    >>> ds["elevation"] = (("y", "x"), np.tile(10.0 - x, (2, 1)))
    >>> ds["max_depth"][1, :3] = [0.5, 1.0, 0.25]
    >>> ds.attrs.update(grid_dx=2.0, grid_dy=2.0, grid_x_of_lower_left=0.0,
    ...                 grid_y_of_lower_left=0.0)
    >>> profile = path_profile(ds, [(0.0, 0.0), (10.0, 0.0)])
    >>> profile["s"].values.tolist(), profile["max_depth"].values.tolist()
    ([0.0, 2.0, 4.0, 6.0, 8.0, 10.0], [0.5, 1.0, 0.25, 0.0, 0.0, 0.0])
    >>> profile["elevation"].values.tolist(), profile["nodes"].values.tolist()
    ([10.0, 8.0, 6.0, 4.0, 2.0, 0.0], [2, 2, 2, 2, 2, 2])
    >>> path_profile(ds, [(0.0, 0.0), (10.0, 0.0)], width=2.0)["max_depth"].values.tolist()
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    """
    ds, line, coordinates = _located(run, path)
    s = coordinates["s"].values
    step = _spacing(ds, spacing)
    # A length that is a multiple of the step keeps its end point despite rounding.
    n_points = int(np.floor(line.length / step * (1.0 + 1e-12))) + 1
    inside = in_domain(coordinates, width)
    # Halfway nodes go up: rounding half to even would leave every other section empty
    # where the nodes lie halfway between the points (a path starting half a cell off them).
    section = np.minimum(np.floor(s[inside] / step + 0.5).astype(int), n_points - 1)
    along = step * np.arange(n_points)
    px, py = line.point_at(along)
    variables = {}
    for name in RUN_MAPS:
        earliest = name == "arrival_time"
        values = _reduced(section, ds[name].values[inside], n_points, earliest)
        attrs = dict(ds[name].attrs)
        which = "earliest" if earliest else "largest"
        attrs["long_name"] = f"{attrs.get('long_name', name)}, {which} across the path"
        attrs.pop("grid_mapping", None)
        variables[name] = ("s", values, attrs)
    release = _release(ds)[inside]
    variables["release"] = ("s", np.bincount(section[release], minlength=n_points) > 0,
                            {"long_name": "Cross-section holds a node of the release"})  # fmt: skip
    if "depth" in ds and "time" in ds["depth"].dims:
        first = np.where(release, ds["depth"].isel(time=0).values[inside], 0.0)
        variables["release_depth"] = ("s", _reduced(section, first, n_points, False),
                                      {"units": "m", "long_name": "Release depth (first frame), "
                                       "largest across the path"})  # fmt: skip
    variables["nodes"] = ("s", np.bincount(section, minlength=n_points),
                          {"long_name": "Number of nodes in the cross-section"})  # fmt: skip
    variables["elevation"] = ("s", _bed_at(ds, px, py),
                              {"units": "m", "long_name": "Bed elevation on the path"})  # fmt: skip
    return xr.Dataset(
        variables,
        coords={
            "s": ("s", along, {"units": "m", "long_name": "Distance along the path"}),
            "x": ("s", px, {"units": "m", "long_name": "x of the point of the path"}),
            "y": ("s", py, {"units": "m", "long_name": "y of the point of the path"}),
        },
        attrs={"path_length": line.length, "width": "None" if width is None else float(width),
               "spacing": step, "attribute_units": "path_length: m; width: m; spacing: m"},
    )  # fmt: skip


def runout(run, path, *, variable="max_pressure", threshold=None, width=None):
    """The runout point along a path and the runout angle.

    The runout point is the node of the path's domain farthest along the
    path (largest ``s``) whose ``variable`` is strictly above
    ``threshold``. The runout angle is ``arctan(drop height / travel
    distance)``: the drop height from the top of the release (its highest
    node) to the runout point, over the horizontal distance along the path
    between them (``s`` of the runout point minus ``s`` of the top of the
    release, in the path's coordinates); it is AIMEC's runout angle
    (Fischer 2013), and equals the reach angle of the energy line where the
    material stops.

    Parameters
    ----------
    run, path
        As for :func:`path_profile`.
    variable : str, optional
        The map: ``"max_pressure"`` (Pa), ``"max_depth"`` (m),
        ``"max_speed"`` (m/s), ``"max_momentum_flux"`` (m3/s2) or
        ``"final_depth"`` (m).
    threshold : float or None, optional
        In the map's units; None: :data:`RUNOUT_THRESHOLDS` (1000 Pa,
        0.1 m, 1 m/s; no default for the momentum flux).
    width : float or None, optional
        Full width of the path's domain, m (see :func:`path_profile`).

    Returns
    -------
    Runout

    Raises
    ------
    NoRunoutError
        (a ValueError) If no node of the domain exceeds the threshold.
    ValueError
        For a run without a release (no ``arrival_time`` of 0 s), an
        unknown variable, or as :func:`path_coordinates`.

    Examples
    --------
    A run on a 30 degree plane falling to +x, released at x = 2 m, whose
    peak pressure exceeds 1 kPa up to x = 8 m:

    >>> x, y = np.arange(11.0), np.arange(3.0)
    >>> zeros = np.zeros((3, 11))
    >>> ds = xr.Dataset({name: (("y", "x"), zeros.copy()) for name in RUN_MAPS},
    ...                 coords={"x": x, "y": y})
    >>> ds["elevation"] = (("y", "x"), np.tan(np.radians(30.0)) * (10.0 - x) + zeros)
    >>> ds["arrival_time"][:] = np.nan
    >>> ds["arrival_time"][:, 2] = 0.0
    >>> ds["max_pressure"][1, 2:9] = 1500.0
    >>> ds.attrs.update(grid_dx=1.0, grid_dy=1.0, grid_x_of_lower_left=0.0,
    ...                 grid_y_of_lower_left=0.0)
    >>> point = runout(ds, [(0.0, 1.0), (10.0, 1.0)])
    >>> point.s, point.x, point.travel_distance, round(point.runout_angle, 9)
    (8.0, 8.0, 6.0, 30.0)
    """
    if variable not in RUN_MAPS or variable == "arrival_time":
        choices = [name for name in RUN_MAPS if name != "arrival_time"]
        raise ValueError(f"variable must be one of {choices} (got {variable!r})")
    if threshold is None:
        if variable not in RUNOUT_THRESHOLDS:
            raise ValueError(f"give a threshold for {variable!r} (it has no default)")
        threshold = RUNOUT_THRESHOLDS[variable]
    threshold = float(threshold)
    ds, _, coordinates = _located(run, path)
    release = _release(ds)
    if not release.any():
        raise ValueError("the run has no release: no node has an arrival_time of 0 s")
    s = coordinates["s"].values
    values = ds[variable].values
    units = ds[variable].attrs.get("units", "1")
    node = farthest_node(coordinates, np.nan_to_num(values, nan=-np.inf) > threshold, width)
    if node is None:
        raise NoRunoutError(
            f"no node beside the path has {variable} above {threshold:g} {units} "
            f"(largest there: {np.nanmax(values[in_domain(coordinates, width)], initial=0.0):g})"
        )
    z = ds["elevation"].values
    top = np.unravel_index(np.argmax(np.where(release, z, -np.inf)), z.shape)
    x, y = ds["x"].values, ds["y"].values
    drop = float(z[top] - z[node])
    travel = float(s[node] - s[top])
    return Runout(
        variable=variable, threshold=threshold, units=units,
        s=float(s[node]), x=float(x[node[1]]), y=float(y[node[0]]), elevation=float(z[node]),
        top_s=float(s[top]), top_x=float(x[top[1]]), top_y=float(y[top[0]]),
        top_elevation=float(z[top]), drop_height=drop, travel_distance=travel,
        runout_angle=float(np.degrees(np.arctan2(drop, travel))),
    )  # fmt: skip


# -- internals ---------------------------------------------------------------


def _located(run, path):
    """The run, its path as a Polyline and the path coordinates of its nodes (a Dataset)."""
    ds = open_run(run)
    line = read_path(path)
    reference = run_georeference(ds)
    line = line.in_crs(reference.crs, extent=reference.extent, of="the run")
    x, y = ds["x"].values, ds["y"].values
    half = 0.5 * np.array([float(ds.attrs["grid_dx"]), float(ds.attrs["grid_dy"])])
    low = np.array([x[0], y[0]]) - half
    high = np.array([x[-1], y[-1]]) + half
    outside = np.any((line.vertices < low) | (line.vertices > high), axis=1)
    if outside.any():
        vertex = line.vertices[np.argmax(outside)]
        raise ValueError(
            f"the path leaves the grid: its vertex ({vertex[0]:.12g}, {vertex[1]:.12g}) is outside "
            f"x = {low[0]:.12g}..{high[0]:.12g} m, y = {low[1]:.12g}..{high[1]:.12g} m; "
            "is the path in the run's coordinate reference system?"
        )
    s, l_coordinate = line.coordinates_of(*np.meshgrid(x, y))
    attrs = {"units": "m"}
    coordinates = xr.Dataset(
        {
            "s": (("y", "x"), s, {**attrs, "long_name": "Distance along the path from its start"}),
            "l": (
                ("y", "x"),
                l_coordinate,
                {**attrs, "long_name": "Distance from the path, positive on its left"},
            ),
        },  # fmt: skip
        coords={"x": ds["x"], "y": ds["y"]},
        attrs={"path_length": line.length},
    )
    return ds, line, coordinates


def _spacing(ds, spacing):
    if spacing is None:
        return min(float(ds.attrs["grid_dx"]), float(ds.attrs["grid_dy"]))
    spacing = float(spacing)
    if not spacing > 0.0:
        raise ValueError(f"spacing must be a positive number of metres (got {spacing!r})")
    return spacing


def _release(ds):
    """Nodes where the flow was at the start of the run (arrival time 0 s)."""
    return ds["arrival_time"].values == 0.0


def _reduced(section, values, n_points, earliest):
    """Largest (or, with ``earliest``, smallest) value of each section; NaN where none."""
    out = np.full(n_points, np.inf if earliest else -np.inf)
    # fmin/fmax skip NaN (an arrival time never reached) unless all values are NaN.
    (np.fmin if earliest else np.fmax).at(out, section, values)
    return np.where(np.isfinite(out), out, np.nan)


def _bed_at(ds, px, py):
    """Bilinear elevation at points, kept within the nodes (a path may touch the outer cells)."""
    x, y = ds["x"].values, ds["y"].values
    points = {"x": xr.DataArray(np.clip(px, x[0], x[-1]), dims="p"),
              "y": xr.DataArray(np.clip(py, y[0], y[-1]), dims="p")}  # fmt: skip
    return ds["elevation"].interp(points, method="linear").values
