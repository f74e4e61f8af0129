"""Run datasets as NetCDF-4 files: atomic writes, reading, and the grid of a frame.

:func:`write_run` stores a run's dataset (see
:mod:`~landlab_granularflow.io.schema` for its layout) compressed, under a
temporary name renamed over the target (:func:`replace_atomically`), so that
the target is always either the previous complete file or the new one.
:func:`read_run` loads a file into memory; :func:`dataset_to_grid` rebuilds
the grid of a run with its fields at one frame (:func:`frame_index`).
"""

import os

import numpy as np
import xarray as xr
from landlab import RasterModelGrid

from .georeference import set_crs

#: zlib level of a run file: a run's frames are mostly dry, and level 1
#: compresses them nearly as well as level 4 in half the time (a frame of a
#: real 5 m path: 12 ms against 24, the file 16 % larger).
COMPLEVEL = 1
#: Frames per chunk of a variable of time alone (a series, and time itself):
#: a file grows a frame at a time, and chunks of one value would be slow.
SERIES_CHUNK = 512


def write_run(ds, path, *, complevel=COMPLEVEL):
    """Write a run's dataset to a compressed NetCDF-4 file.

    Every variable is zlib-compressed (with the shuffle filter); ``time`` is
    the unlimited dimension, and a series (a variable of time alone) is
    chunked by :data:`SERIES_CHUNK` frames whatever its length, so that a
    file appended to frame by frame is laid out as one written at once;
    ``arrival_time`` keeps NaN as its ``_FillValue`` and no other variable
    has one. The file is written as ``<path>.partial``
    and renamed, so an interrupted write leaves ``path`` as it was.

    Parameters
    ----------
    ds : xarray.Dataset
        From :meth:`~landlab_granularflow.io.Recorder.to_dataset` or :func:`read_run`.
    path : str or os.PathLike
        File to write (overwritten).
    complevel : int, optional
        zlib compression level, 1 to 9.

    Returns
    -------
    str
        The path written.
    """
    if complevel not in range(1, 10):
        raise ValueError(f"complevel must be an integer from 1 to 9 (got {complevel!r})")
    encoding = {}
    for name, variable in ds.variables.items():
        fill = np.nan if name == "arrival_time" else None
        encoding[name] = {"_FillValue": fill}
        if variable.ndim > 0 and name not in ds.dims:
            encoding[name].update(zlib=True, shuffle=True, complevel=complevel)
        if variable.dims == ("time",):
            encoding[name]["chunksizes"] = (SERIES_CHUNK,)
    unlimited = ("time",) if "time" in ds.dims else None
    return replace_atomically(
        path,
        lambda partial: ds.to_netcdf(partial, engine="netcdf4", format="NETCDF4",
                                     encoding=encoding, unlimited_dims=unlimited),
    )  # fmt: skip


def replace_atomically(path, write):
    """Call ``write(partial)`` for a file next to ``path``, then rename it to ``path``.

    Returns
    -------
    str
        ``path``.
    """
    path = os.fspath(path)
    partial = path + ".partial"
    write(partial)
    os.replace(partial, path)
    return path


def read_run(path):
    """Read a run written by :func:`write_run` into memory.

    Parameters
    ----------
    path : str or os.PathLike
        NetCDF file.

    Returns
    -------
    xarray.Dataset
        With ``time`` as plain seconds (float) and the file closed.
    """
    with xr.open_dataset(path, engine="netcdf4", decode_timedelta=False) as ds:
        return ds.load()


def dataset_to_grid(ds, time=-1):
    """Rebuild the grid of a run, with its fields at one frame.

    Parameters
    ----------
    ds : xarray.Dataset
        From :meth:`~landlab_granularflow.io.Recorder.to_dataset` or :func:`read_run`.
    time : int or float, optional
        Frame to take: an integer is a position along ``time`` (-1, the
        default, is the last frame), a float the time of a frame in s
        (which must be one of ``ds.time`` exactly).

    Returns
    -------
    RasterModelGrid
        With the node statuses, the CRS (where the dataset has one, see
        :mod:`~landlab_granularflow.io.georeference`) and at-node
        fields for every variable with a ``landlab_field`` attribute: the
        recorded fields at that frame, the topography (at the start of the
        recording) and the hazard maps and ``final_erosion`` (which are
        those of the end of the run, whatever the frame). A field recorded
        at every frame takes its value at the frame, not the map's
        (``granular_flow__eroded_depth``).

    Examples
    --------
    >>> import numpy as np
    >>> from landlab import RasterModelGrid
    >>> from landlab_granularflow import ShallowGranularFlow
    >>> from landlab_granularflow.io import Recorder
    >>> grid = RasterModelGrid((4, 5), xy_spacing=2.0)
    >>> _ = grid.add_zeros("topographic__elevation", at="node")
    >>> _ = grid.add_ones("granular_flow__depth", at="node")
    >>> ds = Recorder(ShallowGranularFlow(grid)).to_dataset()
    >>> back = dataset_to_grid(ds)
    >>> back.shape, float(back.dx)
    ((4, 5), 2.0)
    >>> depth = back.at_node["granular_flow__depth"]
    >>> bool(np.array_equal(depth, grid.at_node["granular_flow__depth"]))
    True
    """
    grid = empty_grid(ds)
    index = frame_index(ds, time)
    if "node_status" in ds:
        grid.status_at_node = ds["node_status"].transpose("y", "x").values.ravel().astype(np.uint8)
    # The maps first, so that a field recorded at every frame has the frame's values.
    variables = sorted(ds.data_vars.values(), key=lambda variable: "time" in variable.dims)
    for variable in variables:
        field = variable.attrs.get("landlab_field")
        if field is None:
            continue
        if "time" in variable.dims:
            variable = variable.isel(time=index)
        values = variable.transpose("y", "x").values.ravel().copy()
        grid.add_field(field, values, at="node", units=variable.attrs.get("units"), clobber=True)
    if "crs" in ds and "landlab_crs" in ds["crs"].attrs:
        set_crs(grid, ds["crs"].attrs["landlab_crs"])
    return grid


def empty_grid(ds):
    """The grid of a run's dataset, without fields; a ValueError if ``ds`` has none."""
    needed = ("grid_dx", "grid_dy", "grid_x_of_lower_left", "grid_y_of_lower_left")
    missing = [name for name in needed if name not in ds.attrs]
    if missing or "x" not in ds.coords or "y" not in ds.coords:
        raise ValueError(
            "ds is not a run dataset: it needs x and y coordinates and the global attributes "
            f"{', '.join(needed)} (missing: {', '.join(missing) or 'x/y'})"
        )
    shape = (ds.sizes["y"], ds.sizes["x"])
    spacing = (float(ds.attrs["grid_dx"]), float(ds.attrs["grid_dy"]))
    origin = (float(ds.attrs["grid_x_of_lower_left"]), float(ds.attrs["grid_y_of_lower_left"]))
    grid = RasterModelGrid(shape, xy_spacing=spacing, xy_of_lower_left=origin)
    same_x = np.array_equal(grid.x_of_node.reshape(shape)[0], ds["x"].values)
    if not (same_x and np.array_equal(grid.y_of_node.reshape(shape)[:, 0], ds["y"].values)):
        raise ValueError("ds: the x and y coordinates do not match the grid_* attributes")
    return grid


def frame_index(ds, time):
    """Index of the frame of ``ds`` that ``time`` names: a frame number, or a time in s.

    Raises ``ValueError`` for a time that is not a number or a frame the file
    does not hold.
    """
    n_frames = ds.sizes.get("time", 0)
    if isinstance(time, (bool, np.bool_)) or not isinstance(time, (int, np.integer, float)):
        raise ValueError(f"time must be an integer frame or a float time in s (got {time!r})")
    if isinstance(time, (int, np.integer)):
        if n_frames and -n_frames <= time < n_frames:
            return int(time)
        raise ValueError(f"time={time} is not a frame of a dataset with {n_frames} frame(s)")
    matches = np.flatnonzero(ds["time"].values == time) if n_frames else []
    if len(matches) == 0:
        raise ValueError(
            f"time={time!r} s is not a recorded time; recorded: {ds['time'].values.tolist()}"
        )
    return int(matches[0])
