"""Figures of a run: hazard maps over a hillshade, the front position, two runs compared.

Every function takes what :class:`~landlab_granularflow.io.netcdf.Recorder`
and :func:`~landlab_granularflow.io.netcdf.read_run` give (an
:class:`xarray.Dataset`) and, for maps, also a
:class:`~landlab.RasterModelGrid` that holds the component's fields. Maps
name variables as the dataset does (``"max_depth"``, ``"arrival_time"``,
``"final_depth"``, ``"depth"``, ...); a grid's fields may also be named in
full (``"granular_flow__max_depth"``). The functions draw on ``ax`` when
given one, else on a new figure, and return the figure and its axes; they
never show the figure.
"""

import textwrap
from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from landlab import RasterModelGrid
from matplotlib.colors import LightSource
from matplotlib.colors import Normalize
from matplotlib.colors import TwoSlopeNorm

from .io.netcdf import FIELD_PREFIX
from .io.netcdf import field_attributes
from .io.netcdf import frame_index

#: Variables whose own value decides where a map is dry; the others use ``max_depth``.
DEPTH_VARIABLES = ("depth", "final_depth")
#: Longest line of a colour-bar label, characters.
LABEL_WIDTH = 45
#: Directions accepted by :func:`front_position`.
FRONT_DIRECTIONS = ("x", "-x", "y", "-y", "downslope")
_GRID_ALIASES = {"elevation": "topographic__elevation", "final_depth": "granular_flow__depth"}


@dataclass
class _Map:
    """A 2-D variable on the nodes, rows south to north, and what a plot needs of it."""

    values: np.ndarray
    wet: np.ndarray
    elevation: np.ndarray
    x: np.ndarray
    y: np.ndarray
    long_name: str
    units: str

    @property
    def spacing(self):
        """Node spacing ``(dx, dy)``, m (1 along an axis of a single node)."""
        return tuple(float(c[1] - c[0]) if c.size > 1 else 1.0 for c in (self.x, self.y))

    @property
    def extent(self):
        """``(left, right, bottom, top)`` of the cells around the nodes, m."""
        dx, dy = self.spacing
        return (self.x[0] - dx / 2, self.x[-1] + dx / 2, self.y[0] - dy / 2, self.y[-1] + dy / 2)

    @property
    def label(self):
        """Colour-bar label: long name and units, wrapped onto lines of 45 characters."""
        return textwrap.fill(f"{self.long_name} ({self.units})", width=LABEL_WIDTH)


def hillshade(elevation, dx=1.0, dy=1.0, *, azimuth=315.0, altitude=45.0):
    """Shaded relief of a DEM whose first row is the southern one.

    Parameters
    ----------
    elevation : array_like of float, shape (n_rows, n_cols)
        Elevation, m, rows ordered south to north (Landlab's node order).
    dx, dy : float, optional
        Node spacing, m.
    azimuth : float, optional
        Direction the light comes from, degrees clockwise from north.
    altitude : float, optional
        Height of the light above the horizon, degrees.

    Returns
    -------
    ndarray of float
        Illumination in [0, 1], same shape and row order as ``elevation``.

    Examples
    --------
    With the light from the north-west, a slope that faces north (falling
    towards the last rows) is bright and one that faces south is dark:

    >>> y = np.repeat(np.arange(4.0)[:, np.newaxis], 5, axis=1)
    >>> float(hillshade(-y).mean().round(3)), float(hillshade(y).mean().round(3))
    (0.854, 0.146)
    """
    z = np.asarray(elevation, dtype=float)
    if z.ndim != 2:
        raise ValueError(f"elevation must be a 2-D array (got shape {z.shape})")
    light = LightSource(azdeg=azimuth, altdeg=altitude)
    # LightSource takes the first row as the northern one.
    return light.hillshade(z[::-1], vert_exag=1.0, dx=dx, dy=dy)[::-1]


def plot_hazard_map(
    data,
    variable="max_depth",
    ax=None,
    *,
    time=-1,
    threshold=None,
    cmap="viridis",
    vmin=None,
    vmax=None,
    azimuth=315.0,
    altitude=45.0,
):
    """Draw one map of a run over the hillshade of its terrain.

    Cells where the flow never was are transparent: those whose
    ``max_depth`` (for ``depth`` and ``final_depth``, their own value) is at
    or below ``threshold``, and those where the value is NaN (an
    ``arrival_time`` never reached). By default the threshold is the run's
    arrival depth, so that the map covers the cells that have an arrival
    time and hides the thin film that the scheme leaves around the flow.

    Parameters
    ----------
    data : xarray.Dataset or RasterModelGrid
        A run's dataset, or a grid with the component's fields.
    variable : str, optional
        Map to draw: a hazard map (``"max_depth"``, ``"max_speed"``,
        ``"max_pressure"``, ``"max_momentum_flux"``, ``"arrival_time"``),
        ``"final_depth"``, or a recorded field (``"depth"``...).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).
    time : int or float, optional
        Frame of a recorded field (position, or time in s); ignored for maps.
    threshold : float or None, optional
        Depth at or below which a cell counts as dry, m. None: the
        dataset's ``parameter_arrival_depth`` where it has one, else 0.
    cmap : str or Colormap, optional
        Colour map of the variable.
    vmin, vmax : float, optional
        Limits of the colour scale (default: the range of the wet cells).
    azimuth, altitude : float, optional
        Light of the hillshade, degrees (see :func:`hillshade`).

    Returns
    -------
    fig : matplotlib.figure.Figure
    ax : matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((4, 5), xy_spacing=2.0)
    >>> _ = grid.add_field("topographic__elevation", grid.x_of_node, at="node")
    >>> h = grid.add_zeros("granular_flow__max_depth", at="node", units="m")
    >>> h[6:9] = 1.5
    >>> fig, ax = plot_hazard_map(grid, "max_depth")
    >>> ax.get_xlabel(), fig.axes[1].get_ylabel().splitlines()
    ('x (m)', ['Peak bed-normal granular flow depth since the', 'start of the run (m)'])
    >>> plt.close(fig)
    """
    field = _map_of(data, variable, time, threshold)
    fig, ax = _figure_and_axes(ax)
    norm = Normalize(*_limits([field], vmin, vmax))
    image = _draw(ax, field, norm, cmap, azimuth, altitude)
    fig.colorbar(image, ax=ax, label=field.label)
    return fig, ax


def front_position(ds, *, threshold=0.01, direction="x", variable="depth"):
    """Position of the flow front at every frame of a run.

    Parameters
    ----------
    ds : xarray.Dataset
        A run's dataset with a recorded depth.
    threshold : float, optional
        Depth above which a node counts as reached by the flow, m.
    direction : {"x", "-x", "y", "-y", "downslope"}, optional
        Direction of travel. Along an axis the front is the node coordinate
        farthest that way (the largest x for ``"x"``, the smallest for
        ``"-x"``); ``"downslope"`` measures distance from the lower-left
        node along the mean downhill direction of ``elevation``.
    variable : str, optional
        The recorded depth variable.

    Returns
    -------
    xarray.DataArray
        Front position against ``time``, m; NaN at frames with no node above
        the threshold.

    Examples
    --------
    >>> import xarray as xr
    >>> depth = np.zeros((2, 3, 4))
    >>> depth[0, 1, :2] = 1.0
    >>> depth[1, 1, :3] = 1.0
    >>> ds = xr.Dataset(
    ...     {"depth": (("time", "y", "x"), depth)},
    ...     coords={"time": [0.0, 1.0], "y": [0.0, 1.0, 2.0], "x": [0.0, 2.0, 4.0, 6.0]},
    ... )
    >>> front_position(ds).values.tolist()
    [2.0, 4.0]
    >>> front_position(ds, direction="-x").values.tolist()
    [0.0, 0.0]
    """
    if variable not in ds or ds[variable].dims != ("time", "y", "x"):
        raise ValueError(f"ds has no recorded {variable!r} with dimensions (time, y, x)")
    if direction not in FRONT_DIRECTIONS:
        raise ValueError(f"direction must be one of {FRONT_DIRECTIONS} (got {direction!r})")
    distance, name = _distance_along(ds, direction)
    wet = ds[variable].values > threshold
    along = np.where(wet, distance[np.newaxis], -np.inf).max(axis=(1, 2))
    if direction in ("-x", "-y"):
        along = -along
    along = np.where(wet.any(axis=(1, 2)), along, np.nan)
    attrs = {"units": "m", "long_name": f"Front position {name}"}
    return xr.DataArray(along, coords={"time": ds["time"]}, dims=("time",), attrs=attrs)


def plot_front_position(ds, *, threshold=0.01, direction="x", ax=None, label=None, **line_kw):
    """Plot the front position of a run against time.

    Parameters
    ----------
    ds : xarray.Dataset
        A run's dataset with a recorded depth.
    threshold, direction :
        As for :func:`front_position`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure), e.g. to compare runs.
    label : str, optional
        Legend entry of the line (a legend is drawn when given).
    **line_kw
        Passed to :meth:`matplotlib.axes.Axes.plot`.

    Returns
    -------
    fig : matplotlib.figure.Figure
    ax : matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> import xarray as xr
    >>> ds = xr.Dataset(
    ...     {"depth": (("time", "y", "x"), np.ones((2, 2, 2)))},
    ...     coords={"time": ("time", [0.0, 1.0], {"units": "s"}), "y": [0.0, 1.0], "x": [0.0, 1.0]},
    ... )
    >>> fig, ax = plot_front_position(ds)
    >>> ax.get_xlabel(), ax.get_ylabel()
    ('time (s)', 'Front position along x (m)')
    >>> plt.close(fig)
    """
    front = front_position(ds, threshold=threshold, direction=direction)
    fig, ax = _figure_and_axes(ax)
    ax.plot(front["time"].values, front.values, label=label, **line_kw)
    ax.set_xlabel(f"time ({ds['time'].attrs.get('units', 's')})")
    ax.set_ylabel(f"{front.attrs['long_name']} ({front.attrs['units']})")
    if label is not None:
        ax.legend()
    return fig, ax


def plot_comparison(
    data_a,
    data_b,
    variable="max_depth",
    *,
    labels=("A", "B"),
    time=-1,
    threshold=None,
    cmap="viridis",
    diff_cmap="RdBu_r",
    azimuth=315.0,
    altitude=45.0,
):
    """Two runs side by side on one colour scale, and their difference.

    Parameters
    ----------
    data_a, data_b : xarray.Dataset or RasterModelGrid
        The runs, on the same grid.
    variable : str, optional
        Map to compare (as for :func:`plot_hazard_map`).
    labels : tuple of str, optional
        Names of the two runs, used in the titles.
    time, threshold, cmap, azimuth, altitude :
        As for :func:`plot_hazard_map`.
    diff_cmap : str or Colormap, optional
        Diverging colour map of the difference ``B - A`` (centred on 0).

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : ndarray of matplotlib.axes.Axes
        Run A, run B and the difference.
    """
    if len(labels) != 2:
        raise ValueError(f"labels must name the two runs (got {labels!r})")
    first = _map_of(data_a, variable, time, threshold)
    second = _map_of(data_b, variable, time, threshold)
    same_grid = first.values.shape == second.values.shape
    if not (same_grid and np.array_equal(first.x, second.x) and np.array_equal(first.y, second.y)):
        raise ValueError("the two runs must be on the same grid (same x and y coordinates)")
    fig, axes = plt.subplots(
        1, 3, figsize=(15.0, 4.5), sharex=True, sharey=True, layout="constrained"
    )
    norm = Normalize(*_limits([first, second], None, None))
    for ax, field, label in zip(axes[:2], (first, second), labels, strict=True):
        image = _draw(ax, field, norm, cmap, azimuth, altitude)
        ax.set_title(label)
    fig.colorbar(image, ax=list(axes[:2]), label=first.label)
    difference = _difference(first, second)
    bound = float(np.nanmax(np.abs(difference.values[difference.wet]), initial=0.0)) or 1.0
    image = _draw(axes[2], difference, TwoSlopeNorm(0.0, -bound, bound), diff_cmap,
                  azimuth, altitude)  # fmt: skip
    axes[2].set_title(f"{labels[1]} - {labels[0]}")
    name = first.long_name
    difference.long_name = f"Difference in {name[:1].lower()}{name[1:]}"
    fig.colorbar(image, ax=axes[2], label=difference.label)
    return fig, axes


# -- internals ---------------------------------------------------------------


def _figure_and_axes(ax):
    if ax is None:
        return plt.subplots(layout="constrained")
    return ax.figure, ax


def _limits(fields, vmin, vmax):
    wet = np.concatenate([f.values[f.wet & np.isfinite(f.values)] for f in fields])
    low = float(wet.min()) if vmin is None and wet.size else vmin
    high = float(wet.max()) if vmax is None and wet.size else vmax
    return low, high


def _draw(ax, field, norm, cmap, azimuth, altitude):
    """Hillshade, then the wet cells of ``field``; returns the variable's image."""
    shade = hillshade(field.elevation, *field.spacing, azimuth=azimuth, altitude=altitude)
    common = {"origin": "lower", "extent": field.extent, "interpolation": "nearest"}
    ax.imshow(shade, cmap="gray", vmin=0.0, vmax=1.0, **common)
    colours = plt.get_cmap(cmap).with_extremes(bad=(0.0, 0.0, 0.0, 0.0))
    shown = np.ma.masked_array(field.values, mask=~field.wet | ~np.isfinite(field.values))
    image = ax.imshow(shown, cmap=colours, norm=norm, **common)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    return image


def _difference(first, second):
    values = second.values - first.values
    return _Map(values, first.wet | second.wet, first.elevation, first.x, first.y,
                first.long_name, first.units)  # fmt: skip


def _map_of(data, variable, time, threshold):
    """The map ``variable`` of a dataset or grid, with its dry cells and terrain."""
    if isinstance(data, xr.Dataset):
        values, attrs = _dataset_map(data, variable, time)
        reference = _dataset_map(data, _wet_reference(data, variable), time)[0]
        elevation = _dataset_map(data, "elevation", time)[0]
        x, y = data["x"].values, data["y"].values
    elif isinstance(data, RasterModelGrid):
        values, attrs = _grid_map(data, variable)
        reference = _grid_map(data, _wet_reference(data.at_node, variable))[0]
        elevation = _grid_map(data, "elevation")[0]
        x, y = data.x_of_node.reshape(data.shape)[0], data.y_of_node.reshape(data.shape)[:, 0]
    else:
        raise ValueError(f"data must be an xarray.Dataset or a RasterModelGrid (got {data!r})")
    if threshold is None:
        threshold = float(getattr(data, "attrs", {}).get("parameter_arrival_depth", 0.0))
    wet = (reference > threshold) & np.isfinite(values)
    long_name = attrs.get("long_name", variable)
    return _Map(values, wet, elevation, x, y, long_name, attrs.get("units", "1"))


def _wet_reference(names, variable):
    short = variable[len(FIELD_PREFIX) :] if variable.startswith(FIELD_PREFIX) else variable
    if short in DEPTH_VARIABLES:
        return variable
    for candidate in ("max_depth", FIELD_PREFIX + "max_depth"):
        if candidate in names:
            return candidate
    return variable


def _dataset_map(ds, variable, time):
    if variable not in ds:
        maps = [name for name, v in ds.data_vars.items() if {"y", "x"} <= set(v.dims)]
        raise ValueError(f"the dataset has no variable {variable!r}; maps: {maps}")
    array = ds[variable]
    if "time" in array.dims:
        array = array.isel(time=frame_index(ds, time))
    if set(array.dims) != {"y", "x"}:
        raise ValueError(f"{variable!r} is not a map on (y, x) (dimensions {array.dims})")
    return array.transpose("y", "x").values.astype(float), array.attrs


def _grid_map(grid, variable):
    candidates = (variable, FIELD_PREFIX + variable, _GRID_ALIASES.get(variable, ""))
    field = next((name for name in candidates if name in grid.at_node), None)
    if field is None:
        raise ValueError(
            f"the grid has no field for {variable!r}; fields: {sorted(grid.at_node.keys())}"
        )
    values = np.asarray(grid.at_node[field], dtype=float).reshape(grid.shape)
    return values, field_attributes(grid, field)


def _distance_along(ds, direction):
    """Distance of every node along ``direction``, m, and how to name it."""
    x, y = np.meshgrid(ds["x"].values, ds["y"].values)
    if direction in ("x", "-x"):
        return (x if direction == "x" else -x), f"along {direction}"
    if direction in ("y", "-y"):
        return (y if direction == "y" else -y), f"along {direction}"
    if "elevation" not in ds:
        raise ValueError("direction='downslope' needs the run's elevation")
    z = ds["elevation"].transpose("y", "x").values
    rows, cols = z.shape
    if rows < 2 or cols < 2:
        raise ValueError("direction='downslope' needs a grid of at least 2 x 2 nodes")
    dz_dy, dz_dx = np.gradient(z, ds["y"].values, ds["x"].values)
    east, north = -np.mean(dz_dx), -np.mean(dz_dy)
    length = np.hypot(east, north)
    if length == 0.0:
        raise ValueError("direction='downslope': the terrain has no mean slope")
    distance = ((x - x[0, 0]) * east + (y - y[0, 0]) * north) / length
    return distance, "downslope"


def save_hazard_maps(ds, folder, variables=("max_depth", "max_speed", "arrival_time")):
    """Draw maps of a run with :func:`plot_hazard_map` and save each as a PNG.

    Parameters
    ----------
    ds : xarray.Dataset
        A run's dataset.
    folder : str or os.PathLike
        Existing folder; the files are ``<variable>.png``.
    variables : sequence of str, optional
        Maps to draw.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    written = []
    for variable in variables:
        fig, _ = plot_hazard_map(ds, variable)
        path = Path(folder) / f"{variable}.png"
        fig.savefig(path, dpi=150, bbox_inches="tight")
        plt.close(fig)
        written.append(path)
    return written
