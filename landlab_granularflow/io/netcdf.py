"""Record a ``ShallowGranularFlow`` run as an xarray Dataset and a CF-1.8 NetCDF file.

A :class:`Recorder` follows one run: it advances the component in chunks
that end exactly on the output times and copies the chosen fields at each
of them. :meth:`Recorder.to_dataset` gathers the frames, the hazard maps,
the final deposit, the topography, the node statuses and every parameter of
the run into one :class:`xarray.Dataset`; :func:`write_run` stores it
compressed, and :func:`read_run` and :func:`dataset_to_grid` bring it back.

Layout of a dataset
-------------------
Dimensions ``time`` (unlimited on disk), ``y`` and ``x``; ``x`` and ``y``
are the node coordinates of the grid (ascending, m), ``time`` the simulated
time (s) of each frame.

=====================  =============  =======================================
variable               dimensions     content
=====================  =============  =======================================
``depth`` ...          (time, y, x)   recorded fields, named without their
                                      ``granular_flow__`` prefix
``elevation``          (y, x)         ``topographic__elevation``, m
``node_status``        (y, x)         Landlab's node status (CF flags)
``max_depth`` ...      (y, x)         the hazard maps of the component
                                      (``max_depth``, ``max_speed``,
                                      ``max_pressure``,
                                      ``max_momentum_flux``,
                                      ``arrival_time``); ``arrival_time`` is
                                      NaN (the ``_FillValue``) where the
                                      flow never arrived
``final_depth``        (y, x)         depth when the dataset was made, m
``parameter_<name>``   (y, x)         run parameters that are maps
``crs``                ()             grid mapping, where a CRS is known
=====================  =============  =======================================

Every field and map has ``units`` and ``long_name`` (a parameter map has
units where its name tells them: angles in degree, Voellmy's xi in m s-2);
variables that stand for a Landlab field name it in ``landlab_field``. Global attributes hold
``Conventions = "CF-1.8"``, the package version, every scalar parameter as
``parameter_<name>`` (None and booleans as the strings ``"None"``,
``"True"``, ``"False"``), the grid's origin and spacing, and the volume
budget. Global attributes carry no units of their own: times are s, volumes
m3, lengths m (also listed in the ``attribute_units`` attribute).

Interrupt-safe output
---------------------
A recorder given a ``path`` writes every frame to disk as it is recorded,
so that a run killed at any moment leaves at ``path`` a readable file with
every completed frame and the hazard maps, volumes and ``elapsed_time`` as
of the last one. The frames are appended to a working copy,
``<path>.working`` (a NetCDF-4 file opened, extended and closed again for
each frame: the compression costs one frame, not the whole run), which is
then copied to ``<path>.partial`` and renamed over ``path``. A rename is
atomic, so ``path`` is always either the previous complete file or the new
one; only the working copy can be broken by a kill, and it is rebuilt from
``path`` on resume. A frame of three fields on a 160 x 600 grid costs
45 to 65 ms, the same at the 40th frame as at the second (rewriting the
whole file instead would cost 0.17 to 0.27 s at 11 frames, and 10 to 15 ms
more with each frame).
The copy is a plain copy of the compressed file, cheap for outputs of
moderate size (tens of MB); for much larger ones, record fewer frames or
fields. :meth:`Recorder.close` writes the final file with
:func:`write_run` (what :meth:`Recorder.to_netcdf` writes) and removes the
working copy; :meth:`Recorder.resume` continues recording into the file of
an interrupted run. The files survive the process being killed, not a
power failure (nothing is synced to the disk).
"""

import math
import os
import shutil
import warnings
from datetime import UTC
from datetime import datetime
from pathlib import Path

import netCDF4
import numpy as np
import xarray as xr
from landlab import RasterModelGrid

from ..component import ShallowGranularFlow
from ..version import __version__
from .georeference import georeference_of
from .georeference import names_geographic_crs
from .georeference import set_crs

#: Fields recorded by default.
DEFAULT_FIELDS = ("granular_flow__depth", "granular_flow__x_velocity", "granular_flow__y_velocity")
#: Dataset variable of each hazard map and the Landlab field it copies.
HAZARD_VARIABLES = {
    name: f"granular_flow__{name}"
    for name in ("max_depth", "max_speed", "max_pressure", "max_momentum_flux", "arrival_time")
}
#: Prefix of the component's field names, left out of the variable names.
FIELD_PREFIX = "granular_flow__"
#: Prefix of the global attributes and variables that hold run parameters.
PARAMETER_PREFIX = "parameter_"
#: Units of the global attributes that are physical quantities.
ATTRIBUTE_UNITS = {
    "recording_start_time": "s",
    "elapsed_time": "s",
    "output_interval": "s",
    "released_volume": "m3",
    "final_volume": "m3",
    "outflow_volume": "m3",
    "grid_dx": "m",
    "grid_dy": "m",
    "grid_x_of_lower_left": "m",
    "grid_y_of_lower_left": "m",
}
_ELEVATION = "topographic__elevation"
_DEPTH = "granular_flow__depth"
_STATUS_FLAGS = (0, 1, 2, 3, 4)
_STATUS_MEANINGS = "core fixed_value fixed_gradient looped closed"


def variable_name(field):
    """Name of the dataset variable that records a Landlab field.

    Examples
    --------
    >>> variable_name("granular_flow__x_velocity")
    'x_velocity'
    >>> variable_name("soil__thickness")
    'soil__thickness'
    """
    return field[len(FIELD_PREFIX) :] if field.startswith(FIELD_PREFIX) else field


class Recorder:
    """Follow a ``ShallowGranularFlow`` run and sample its fields at output times.

    The state at the moment the recorder is made is the first frame; later
    frames fall on the output times ``t0 + k * interval`` (``t0`` the
    component's elapsed time at the start, ``k = 1, 2, ...``), each computed
    from ``t0`` and ``k`` rather than summed, and the component's clock
    lands exactly on them. Drive the run with :meth:`run` (which stops on
    every output time), or advance the component yourself and call
    :meth:`record` to add a frame at its current time.

    Parameters
    ----------
    flow : ShallowGranularFlow
        The component to follow.
    interval : float or None, optional
        Output interval, s of simulated time; None records only the first
        frame, the frames of :meth:`record` and the end of each :meth:`run`.
    fields : sequence of str, optional
        At-node fields to sample (default depth and the two velocities).
        The hazard maps and the topography are written once as maps and may
        not be listed.
    crs : str, pyproj.CRS or None, optional
        Coordinate reference system of the grid's x and y (an EPSG code
        such as ``"EPSG:2056"`` or WKT). Default: the CRS that
        :mod:`landlab_granularflow.io.georeference` keeps with the grid,
        if any.
    path : str, os.PathLike or None, optional
        Write every frame to this NetCDF file as it is recorded (see
        "Interrupt-safe output" in the module docstring); :meth:`close`,
        or the end of a ``with`` block, writes the final file. None keeps
        the frames in memory only (write them with :meth:`to_netcdf`).

    Examples
    --------
    >>> import numpy as np
    >>> from landlab import RasterModelGrid
    >>> from landlab_granularflow import ShallowGranularFlow
    >>> grid = RasterModelGrid((5, 8), xy_spacing=1.0)
    >>> grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    >>> _ = grid.add_zeros("topographic__elevation", at="node")
    >>> h = grid.add_zeros("granular_flow__depth", at="node")
    >>> h[grid.core_nodes[grid.x_of_node[grid.core_nodes] == 2.0]] = 1.0
    >>> flow = ShallowGranularFlow(grid, rheology="hydraulic", reference_slope=30.0)
    >>> recorder = Recorder(flow, interval=0.25)
    >>> recorder.run(1.0)
    >>> recorder.times.tolist()
    [0.0, 0.25, 0.5, 0.75, 1.0]
    >>> ds = recorder.to_dataset()
    >>> ds["depth"].dims, ds["depth"].attrs["units"], ds.attrs["Conventions"]
    (('time', 'y', 'x'), 'm', 'CF-1.8')
    >>> ds.attrs["parameter_rheology"], ds.attrs["parameter_reference_slope"]
    ('hydraulic', 30.0)

    Written to a file and read back:

    >>> import os, tempfile
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = recorder.to_netcdf(os.path.join(folder, "run.nc"))
    ...     back = read_run(path)
    >>> bool(back["depth"].equals(ds["depth"]))
    True

    Streamed to a file frame by frame, readable at any moment:

    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = os.path.join(folder, "streamed.nc")
    ...     with Recorder(flow, interval=0.25, path=path) as streaming:
    ...         streaming.run(0.5)
    ...         read_run(path)["time"].values.tolist()
    ...     read_run(path)["time"].values.tolist()
    [1.0, 1.25, 1.5]
    [1.0, 1.25, 1.5]
    """

    def __init__(self, flow, *, interval=None, fields=DEFAULT_FIELDS, crs=None, path=None):
        self._configure(flow, interval, fields, crs, path)
        self._start = flow.elapsed_time
        self._released = flow.total_volume
        self._sample()

    def _configure(self, flow, interval, fields, crs, path):
        """Check and keep the settings; no frame yet."""
        if not isinstance(flow, ShallowGranularFlow):
            raise ValueError(f"flow must be a ShallowGranularFlow (got {type(flow).__name__})")
        self._flow = flow
        self._interval = _checked_interval(interval)
        self._fields = _checked_fields(flow.grid, fields)
        self._crs = georeference_of(flow.grid).crs if crs is None else crs
        self._grid_mapping = _crs_variable(self._crs)  # checks it early
        self._path = None if path is None else os.fspath(path)
        self._working = None if path is None else self._path + ".working"
        self._drop_working_copy()  # one left by a killed run is not this recording's
        self._next = 1  # index k of the next output time t0 + k * interval
        self._times = []
        self._frames = {field: [] for field in self._fields}

    @classmethod
    def resume(cls, flow, path):
        """Continue recording into the file of an interrupted run.

        ``flow`` must be the run's component brought back to a time of the
        run, with :meth:`ShallowGranularFlow.read_checkpoint`. The frames of
        the file up to that time are kept (later ones, written after the
        checkpoint, are dropped: the run computes them again) and the
        recorder goes on with the file's interval, fields and CRS, writing
        to ``path`` as a recorder made with ``path=`` does. A run resumed
        this way gives the same file as one that was never interrupted.

        Parameters
        ----------
        flow : ShallowGranularFlow
            The component, at the time to continue from.
        path : str or os.PathLike
            The NetCDF file of the run (written with ``path=``).

        Returns
        -------
        Recorder

        Raises
        ------
        ValueError
            If the file is not of this run (grid, DEM or parameters differ),
            or it lacks frames up to the component's time.
        """
        ds = read_run(path)
        where = f"cannot resume {os.fspath(path)!r}"
        _check_same_run(ds, flow, where)
        times = ds["time"].values
        kept = times <= flow.elapsed_time
        if not kept.any():
            raise ValueError(
                f"{where}: its first frame ({times[:1].tolist()} s) is after the "
                f"component's time ({flow.elapsed_time!r} s)"
            )
        fields = [variable.attrs["landlab_field"] for variable in ds.data_vars.values()
                  if "time" in variable.dims and "landlab_field" in variable.attrs]  # fmt: skip
        interval = ds.attrs["output_interval"]
        crs = ds["crs"].attrs.get("landlab_crs") if "crs" in ds else None
        recorder = cls.__new__(cls)
        recorder._configure(flow, None if interval == "None" else interval, fields, crs, path)
        recorder._start = float(ds.attrs["recording_start_time"])
        recorder._released = float(ds.attrs["released_volume"])
        recorder._times = times[kept].tolist()
        for field in fields:
            recorder._frames[field] = list(ds[variable_name(field)].values[kept])
        recorder._move_schedule_past(recorder._times[-1])
        missing = recorder.next_output_time()
        if missing is not None and missing < flow.elapsed_time:
            raise ValueError(
                f"{where}: it has no frame at {missing!r} s, an output time before the "
                f"component's time ({flow.elapsed_time!r} s)"
            )
        recorder._stream()
        return recorder

    @property
    def flow(self):
        """The component followed."""
        return self._flow

    @property
    def interval(self):
        """Output interval, s (None: no regular outputs)."""
        return self._interval

    @property
    def fields(self):
        """Names of the fields sampled at every frame."""
        return self._fields

    @property
    def path(self):
        """The file the frames are written to as they are recorded (None: in memory only)."""
        return self._path

    @property
    def times(self):
        """Times of the frames recorded so far, s (a copy)."""
        return np.array(self._times, dtype=float)

    def next_output_time(self):
        """Time of the next regular output, s (None without an interval)."""
        if self._interval is None:
            return None
        return self._start + self._next * self._interval

    def record(self):
        """Add a frame with the component's state at its current time.

        A second frame at the time of the last one replaces it (a driver may
        have changed the fields in between). Regular output times that the
        component passed without a frame are skipped with a warning.

        Returns
        -------
        float
            Time of the frame, s.
        """
        self._skip_passed_outputs()
        self._sample()
        return self._times[-1]

    def run(self, duration, *, sample_end=False):
        """Advance the component by ``duration`` s, recording every output time.

        The component is stepped with ``run_one_step`` in chunks that end on
        each output time in ``(now, now + duration]``, where a frame is
        taken. Without an interval, or with ``sample_end=True``, the end of
        the run is recorded as well. An end within 1e-9 intervals of an
        output time is moved onto it (so that ``run(0.3)`` with an interval
        of 0.1 s ends on the output time ``3 * 0.1``).

        Parameters
        ----------
        duration : float
            Simulated time to advance, s (>= 0).
        sample_end : bool, optional
            Also record the end of the run when it is not an output time.
        """
        duration = float(duration)
        if not math.isfinite(duration) or duration < 0.0:
            raise ValueError(
                f"duration must be a finite, non-negative number of seconds (got {duration!r})"
            )
        self._skip_passed_outputs()
        now = self._flow.elapsed_time
        if self._times[-1] < now and now == self.next_output_time():
            self._sample()
        end = self._snapped(now + duration)
        while self._interval is not None and self.next_output_time() <= end:
            self._advance_to(self.next_output_time())
            self._sample()
        self._advance_to(end)
        if self._times[-1] < end and (sample_end or self._interval is None):
            self._sample()

    def to_dataset(self):
        """The run as an :class:`xarray.Dataset` (see the module docstring).

        The hazard maps, ``final_depth`` and the volume budget are those of
        the component now, which may be later than the last frame.
        """
        grid = self._flow.grid
        crs = self._grid_mapping
        mapping = {} if crs is None else {"grid_mapping": "crs"}
        data_vars = {
            variable_name(field): (
                ("time", "y", "x"),
                np.stack(self._frames[field]),
                {**field_attributes(grid, field), **mapping},
            )
            for field in self._fields
        }
        data_vars.update(_map_variables(grid, mapping))
        data_vars.update(_parameter_variables(self._flow.parameters, grid.shape, mapping))
        if crs is not None:
            data_vars["crs"] = crs
        coords = _coordinates(grid, self.times, geographic=_is_geographic(self._crs))
        return xr.Dataset(data_vars, coords=coords, attrs=self._global_attrs())

    def to_netcdf(self, path, *, complevel=4):
        """Write :meth:`to_dataset` to a NetCDF-4 file with :func:`write_run`.

        Returns
        -------
        str
            The path written.
        """
        return write_run(self.to_dataset(), path, complevel=complevel)

    def close(self):
        """Write the final file to :attr:`path` and remove the working copy.

        The final file is what :meth:`to_netcdf` writes (compressed, the
        hazard maps and volumes of the component now). Frames recorded
        afterwards are streamed again. Without a path, nothing is written.

        Returns
        -------
        str or None
            The path written.
        """
        if self._path is None:
            return None
        written = self.to_netcdf(self._path)
        self._drop_working_copy()
        return written

    def __enter__(self):
        return self

    def __exit__(self, kind, error, traceback):
        """Close on success; after an error keep the file of the last complete frame."""
        if kind is None:
            self.close()
        else:
            self._drop_working_copy()

    # -- internals ---------------------------------------------------------

    def _sample(self):
        grid = self._flow.grid
        time = self._flow.elapsed_time
        if self._times and time < self._times[-1]:
            raise ValueError(
                f"the component's time ({time!r} s) is before the last frame "
                f"({self._times[-1]!r} s): frames must advance in time"
            )
        replace = bool(self._times) and time == self._times[-1]
        for field in self._fields:
            frame = grid.at_node[field].reshape(grid.shape).copy()
            if replace:
                self._frames[field][-1] = frame
            else:
                self._frames[field].append(frame)
        if not replace:
            self._times.append(time)
        self._move_schedule_past(time)
        if self._path is not None:
            self._stream()

    def _drop_working_copy(self):
        if self._working is not None:
            Path(self._working).unlink(missing_ok=True)

    def _stream(self):
        """Put the last frame into the working copy and publish the copy at :attr:`path`."""
        working = self._working
        if os.path.exists(working):
            self._append_last_frame(working)
        else:
            write_run(self.to_dataset(), working)
        _replace_atomically(self._path, lambda partial: shutil.copyfile(working, partial))

    def _append_last_frame(self, working):
        """Write the last frame, the maps and the attributes into the working copy."""
        index = len(self._times) - 1
        with netCDF4.Dataset(working, "a") as nc:
            nc["time"][index] = self._times[index]
            for field in self._fields:
                nc[variable_name(field)][index] = self._frames[field][index]
            for name, (_, values, _) in _map_variables(self._flow.grid, {}).items():
                nc[name][:] = values
            nc.setncatts(self._global_attrs())

    def _move_schedule_past(self, time):
        while self._interval is not None and self.next_output_time() <= time:
            self._next += 1

    def _skip_passed_outputs(self):
        now = self._flow.elapsed_time
        first = self._next
        while self._interval is not None and self.next_output_time() < now:
            self._next += 1
        if self._next > first:
            warnings.warn(
                f"the component passed {self._next - first} output time(s) without a frame "
                f"(it was advanced outside the recorder to {now!r} s); they are skipped",
                stacklevel=3,
            )

    def _snapped(self, end):
        """``end``, moved onto the output time within 1e-9 intervals of it, if any."""
        if self._interval is None:
            return end
        nearest = self._start + round((end - self._start) / self._interval) * self._interval
        return nearest if abs(nearest - end) <= 1e-9 * self._interval else end

    def _advance_to(self, target):
        """Step the component so that its clock reads exactly ``target``."""
        flow = self._flow
        if flow.elapsed_time == target:
            return
        flow.run_one_step(target - flow.elapsed_time)
        if flow.elapsed_time != target:
            # The difference of two close floats is exact (Sterbenz), so the
            # second step lands on the target.
            flow.run_one_step(target - flow.elapsed_time)

    def _global_attrs(self):

        flow = self._flow
        grid = flow.grid
        attrs = {
            "Conventions": "CF-1.8",
            "title": "ShallowGranularFlow run",
            "source": f"landlab_granularflow {__version__}",
            "landlab_granularflow_version": __version__,
            "history": f"{datetime.now(UTC):%Y-%m-%dT%H:%M:%SZ} recorded with "
            "landlab_granularflow.io.netcdf.Recorder",
            "recording_start_time": self._start,
            "elapsed_time": flow.elapsed_time,
            "output_interval": "None" if self._interval is None else self._interval,
            "released_volume": self._released,
            "final_volume": flow.total_volume,
            "outflow_volume": flow.volume_outflow,
            "grid_dx": float(grid.dx),
            "grid_dy": float(grid.dy),
            "grid_x_of_lower_left": float(grid.xy_of_lower_left[0]),
            "grid_y_of_lower_left": float(grid.xy_of_lower_left[1]),
            "attribute_units": "; ".join(f"{k}: {v}" for k, v in ATTRIBUTE_UNITS.items()),
        }
        attrs.update(_parameter_attrs(flow.parameters, grid.shape))
        return attrs


# -- validation ---------------------------------------------------------------


def _checked_interval(interval):
    if interval is None:
        return None
    value = float(interval)
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(
            f"interval must be a positive number of seconds or None (got {interval!r})"
        )
    return value


def _checked_fields(grid, fields):
    if isinstance(fields, str):
        fields = (fields,)
    fields = tuple(fields)
    if not fields:
        raise ValueError("fields must name at least one at-node field to record")
    once = set(HAZARD_VARIABLES.values()) | {_ELEVATION}
    for field in fields:
        if field in once:
            raise ValueError(
                f"{field!r} is written once as a map; record time series of other fields"
            )
        if field not in grid.at_node:
            raise ValueError(
                f"{field!r} is not a field at the grid's nodes; "
                f"choose from {sorted(grid.at_node.keys())}"
            )
    if len(set(fields)) != len(fields):
        raise ValueError(f"fields lists a field twice: {list(fields)}")
    return fields


def _check_same_run(ds, flow, where):
    """Raise a ValueError unless ``ds`` was recorded on the grid, DEM and parameters of ``flow``."""
    grid = flow.grid
    recorded = _empty_grid(ds)
    same_nodes = recorded.shape == grid.shape and all(
        np.array_equal(a, b)
        for a, b in ((recorded.x_of_node, grid.x_of_node), (recorded.y_of_node, grid.y_of_node))
    )
    if not same_nodes:
        raise ValueError(
            f"{where}: it was recorded on a grid of {recorded.shape} nodes from "
            f"{tuple(recorded.xy_of_lower_left)}, spacing {(recorded.dx, recorded.dy)}; "
            f"the component's grid has {grid.shape} nodes from {tuple(grid.xy_of_lower_left)}, "
            f"spacing {(grid.dx, grid.dy)}"
        )
    if not np.array_equal(ds["elevation"].values.ravel(), grid.at_node[_ELEVATION]):
        raise ValueError(f"{where}: it was recorded on another DEM ({_ELEVATION} differs)")
    expected = _parameter_attrs(flow.parameters, grid.shape)
    found = {name: value for name, value in ds.attrs.items() if name.startswith(PARAMETER_PREFIX)}
    differ = [name for name in sorted(expected.keys() | found.keys())
              if expected.get(name) != found.get(name)]  # fmt: skip
    for name, (_, values, _) in _parameter_variables(flow.parameters, grid.shape, {}).items():
        if name not in ds or not np.array_equal(ds[name].values, values):
            differ.append(name)
    if differ:
        raise ValueError(
            f"{where}: it was recorded with other parameters than the component's: "
            f"{', '.join(differ)}"
        )


# -- variables ----------------------------------------------------------------


def field_attributes(grid, field):
    """``units``, ``long_name`` and ``landlab_field`` of a field on the grid."""
    info = ShallowGranularFlow._info.get(field)
    units = grid.at_node.units.get(field) if field in grid.at_node else None
    if units in (None, "?"):
        units = info["units"] if info else "1"
    return {
        "units": units,
        "long_name": info["doc"] if info else field.replace("__", " ").replace("_", " "),
        "landlab_field": field,
    }


def _map_variables(grid, mapping):
    """The topography, node statuses, hazard maps and final deposit, (y, x)."""

    def as_map(field):
        return grid.at_node[field].reshape(grid.shape).copy()

    dims = ("y", "x")
    elevation_attrs = {**field_attributes(grid, _ELEVATION), "standard_name": "surface_altitude"}
    status_attrs = {
        "long_name": "Landlab node status",
        "units": "1",
        "flag_values": np.array(_STATUS_FLAGS, dtype=np.int8),
        "flag_meanings": _STATUS_MEANINGS,
    }
    variables = {
        "elevation": (dims, as_map(_ELEVATION), {**elevation_attrs, **mapping}),
        "node_status": (dims, np.asarray(grid.status_at_node, np.int8).reshape(grid.shape),
                        {**status_attrs, **mapping}),
    }  # fmt: skip
    for name, field in HAZARD_VARIABLES.items():
        variables[name] = (dims, as_map(field), {**field_attributes(grid, field), **mapping})
    variables["arrival_time"][2]["comment"] = "NaN where the flow never arrived"
    variables["final_depth"] = (
        dims,
        as_map(_DEPTH),
        {"units": "m", "long_name": "Bed-normal thickness of the deposit at the end of the run",
         **mapping},
    )  # fmt: skip
    return variables


def _coordinates(grid, times, geographic=False):
    axis_names = ("longitude", "latitude") if geographic else (None, None)
    coords = {
        "time": ("time", times, {"units": "s", "long_name": "Simulated time", "axis": "T"}),
    }
    values = (grid.x_of_node.reshape(grid.shape)[0], grid.y_of_node.reshape(grid.shape)[:, 0])
    for name, value, standard in zip(("x", "y"), values, axis_names, strict=True):
        attrs = {"units": "m", "long_name": f"{name} coordinate of the nodes", "axis": name.upper()}
        if geographic:
            attrs.update(
                standard_name=standard, units=f"degrees_{'east' if name == 'x' else 'north'}"
            )
        else:
            attrs["standard_name"] = f"projection_{name}_coordinate"
        coords[name] = (name, value.copy(), attrs)
    return coords


# -- parameters ---------------------------------------------------------------


def _parameter_kind(value, shape):
    """("map", 2-D array), ("array", 1-D array) or ("attr", attribute value)."""
    if isinstance(value, (list, tuple)):
        value = np.asarray(value)
    if isinstance(value, np.ndarray) and value.ndim > 0:
        if value.size == shape[0] * shape[1]:
            return "map", value.reshape(shape).copy()
        return "array", value.ravel().copy()
    if isinstance(value, np.ndarray):
        value = value.item()
    if value is None or isinstance(value, (bool, np.bool_)):
        return "attr", str(None if value is None else bool(value))
    if isinstance(value, (int, np.integer)):
        return "attr", int(value)
    if isinstance(value, (float, np.floating)):
        return "attr", float(value)
    return "attr", str(value)


def _parameter_units(name):
    if name.endswith(("angle", "slope")):
        return "degree"
    if name.endswith("xi"):
        return "m s-2"
    return None


def _parameter_attrs(parameters, shape):
    attrs = {}
    for key, value in parameters.items():
        kind, converted = _parameter_kind(value, shape)
        if kind == "attr":
            attrs[PARAMETER_PREFIX + key] = converted
    return attrs


def _parameter_variables(parameters, shape, mapping):
    variables = {}
    for key, value in parameters.items():
        kind, array = _parameter_kind(value, shape)
        if kind == "attr":
            continue
        name = PARAMETER_PREFIX + key
        attrs = {"long_name": f"Run parameter {key}", "parameter": key}
        units = _parameter_units(key)
        if units is not None:
            attrs["units"] = units
        if kind == "map":
            variables[name] = (("y", "x"), array, {**attrs, **mapping})
        else:
            variables[name] = ((f"{name}_index",), array, attrs)
    return variables


def run_parameters(ds):
    """The run parameters stored in a dataset, as a dict like ``flow.parameters``.

    Scalars come from the ``parameter_<name>`` global attributes (the strings
    ``"None"``, ``"True"`` and ``"False"`` become None and booleans), maps
    from the variables that carry a ``parameter`` attribute (as arrays of
    one value per node, in node order).

    Examples
    --------
    >>> import xarray as xr
    >>> ds = xr.Dataset(attrs={"parameter_cfl": 0.4, "parameter_reference_slope": "None"})
    >>> run_parameters(ds)
    {'cfl': 0.4, 'reference_slope': None}
    """
    words = {"None": None, "True": True, "False": False}
    parameters = {}
    for name, value in ds.attrs.items():
        if name.startswith(PARAMETER_PREFIX):
            key = name[len(PARAMETER_PREFIX) :]
            if isinstance(value, str):
                value = words.get(value, value)
            elif isinstance(value, np.generic):
                value = value.item()
            parameters[key] = value
    for variable in ds.data_vars.values():
        if "parameter" in variable.attrs:
            parameters[variable.attrs["parameter"]] = variable.values.ravel().copy()
    return parameters


# -- coordinate reference system ----------------------------------------------


def _as_pyproj(crs):
    try:
        import pyproj
    except ImportError:
        return None
    try:
        return pyproj.CRS.from_user_input(crs)
    except pyproj.exceptions.CRSError as error:
        raise ValueError(
            f"crs is not a coordinate reference system pyproj knows: {crs!r}"
        ) from error


def _is_geographic(crs):
    if crs is None:
        return False
    parsed = _as_pyproj(crs)
    if parsed is not None:
        return bool(parsed.is_geographic)
    return names_geographic_crs(str(crs))


def _crs_variable(crs):
    """The ``crs`` grid-mapping variable (a scalar with CF attributes), or None."""
    if crs is None:
        return None
    parsed = _as_pyproj(crs)
    if parsed is None:
        if not isinstance(crs, str):
            raise ValueError(
                f"without pyproj, crs must be a WKT or 'EPSG:<code>' string (got {crs!r})"
            )
        is_code = crs.strip().upper().startswith("EPSG:")
        attrs = {"epsg_code": crs.strip()} if is_code else {"crs_wkt": crs, "spatial_ref": crs}
    else:
        with warnings.catch_warnings():
            # Some projections lose a parameter in CF terms; crs_wkt keeps it.
            warnings.simplefilter("ignore", UserWarning)
            cf = parsed.to_cf()
        attrs = {k: v for k, v in cf.items() if v is not None}
        attrs["spatial_ref"] = attrs.get("crs_wkt", parsed.to_wkt())
    attrs["landlab_crs"] = crs if isinstance(crs, str) else parsed.to_string()
    return ((), np.int32(0), attrs)


# -- files --------------------------------------------------------------------


def write_run(ds, path, *, complevel=4):
    """Write a run's dataset to a compressed NetCDF-4 file.

    Every variable is zlib-compressed (with the shuffle filter); ``time`` is
    the unlimited dimension; ``arrival_time`` keeps NaN as its ``_FillValue``
    and no other variable has one. The file is written as ``<path>.partial``
    and renamed, so an interrupted write leaves ``path`` as it was.

    Parameters
    ----------
    ds : xarray.Dataset
        From :meth:`Recorder.to_dataset` or :func:`read_run`.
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
    unlimited = ("time",) if "time" in ds.dims else None
    return _replace_atomically(
        path,
        lambda partial: ds.to_netcdf(partial, engine="netcdf4", format="NETCDF4",
                                     encoding=encoding, unlimited_dims=unlimited),
    )  # fmt: skip


def _replace_atomically(path, write):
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
        From :meth:`Recorder.to_dataset` or :func:`read_run`.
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
        recorded fields at that frame, the topography and the hazard maps
        (which are those of the end of the run, whatever the frame).

    Examples
    --------
    >>> import numpy as np
    >>> from landlab import RasterModelGrid
    >>> from landlab_granularflow import ShallowGranularFlow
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
    grid = _empty_grid(ds)
    index = frame_index(ds, time)
    if "node_status" in ds:
        grid.status_at_node = ds["node_status"].transpose("y", "x").values.ravel().astype(np.uint8)
    for variable in ds.data_vars.values():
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


def _empty_grid(ds):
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
