"""Follow a ``ShallowGranularFlow`` run: sample its fields at output times and stream them.

A :class:`Recorder` copies the chosen fields of a component at each output
time; it does not step the component itself:
:func:`landlab_granularflow.driver.advance` does, calling the recorder back
at each output time (:meth:`Recorder.run` is that call for the recorder's
own output times). :meth:`Recorder.to_dataset` gathers the frames, the hazard
maps, the final deposit, the topography, the node statuses and every
parameter of the run into one :class:`xarray.Dataset` (laid out as
:mod:`~landlab_granularflow.io.schema` describes); with a ``path`` the
frames go to a NetCDF file as they are recorded, and :meth:`Recorder.resume`
continues the file of an interrupted run.

Interrupt-safe output
---------------------
A recorder given a ``path`` writes every frame to disk as it is recorded,
so that a run killed at any moment leaves at ``path`` a readable file with
the frames up to the last one *published* and the hazard maps, volumes and
``elapsed_time`` as of it. The frames are appended to a working copy,
``<path>.working``, a NetCDF-4 file held open between frames: a frame
costs the compression of its own fields (a few ms on a 500 x 500 grid,
where the flow covers a few percent of it), not a pass over the file. To
publish (:meth:`Recorder.publish`), the recorder writes the hazard maps
and the attributes into the working copy, closes it, copies it to
``<path>.partial`` and renames that over ``path``. A rename is atomic, so
``path`` is always either the previous published file or the new one;
only the working copy can be broken by a kill, and it is rebuilt from
``path`` on resume. By default every frame is published as it is
recorded; with ``publish_frames=False`` a driver publishes when it
chooses (:func:`landlab_granularflow.runner.run` does so with each
checkpoint, by wall time), for the copy costs a pass over the file.
:meth:`Recorder.close` writes the maps and attributes of the component now
into the working copy and renames it to ``path``: the final file, with
what :meth:`Recorder.to_netcdf` would write, without writing it again.
After an error the frames recorded are published before the working copy
is dropped. :meth:`Recorder.resume` continues recording into the file of
an interrupted run. The files survive the process being killed, not a
power failure (nothing is synced to the disk).
"""

import math
import os
import shutil
import warnings
from pathlib import Path

import netCDF4
import numpy as np
import xarray as xr

from ..component import ShallowGranularFlow
from ..driver import advance
from ..driver import output_times
from ..driver import snapped_end
from .files import COMPLEVEL
from .files import empty_grid
from .files import read_run
from .files import replace_atomically
from .files import write_run
from .georeference import georeference_of
from .schema import ELEVATION_FIELD
from .schema import HAZARD_VARIABLES
from .schema import PARAMETER_PREFIX
from .schema import coordinates
from .schema import crs_variable
from .schema import field_attributes
from .schema import global_attributes
from .schema import is_geographic
from .schema import map_variables
from .schema import parameter_attributes
from .schema import parameter_variables
from .schema import run_series
from .schema import series_variables
from .schema import variable_name

#: Fields recorded by default.
DEFAULT_FIELDS = ("granular_flow__depth", "granular_flow__x_velocity", "granular_flow__y_velocity")


class Recorder:
    """Follow a ``ShallowGranularFlow`` run and sample its fields at output times.

    The state at the moment the recorder is made is the first frame; later
    frames fall on the output times ``t0 + k * interval`` (``t0`` the
    component's elapsed time at the start, ``k = 1, 2, ...``), each computed
    from ``t0`` and ``k`` rather than summed, and the component's clock
    lands exactly on them. Drive the run with :meth:`run` (which stops on
    every output time), or with :func:`~landlab_granularflow.driver.advance`
    to the times of :meth:`stops`, or advance the component yourself and
    call :meth:`record` to add a frame at its current time.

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
    publish_frames : bool, optional
        With a ``path``, publish the file at ``path`` after every frame
        (default); False leaves that to :meth:`publish` and :meth:`close`.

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

    def __init__(
        self, flow, *, interval=None, fields=DEFAULT_FIELDS, crs=None, path=None,
        publish_frames=True,
    ):  # fmt: skip
        self._configure(flow, interval, fields, crs, path, publish_frames)
        self._start = flow.elapsed_time
        self._released = flow.total_volume
        grid = flow.grid
        self._elevation = grid.at_node[ELEVATION_FIELD].reshape(grid.shape).copy()
        self._sample()

    def _configure(self, flow, interval, fields, crs, path, publish_frames):
        """Check and keep the settings; no frame yet."""
        if not isinstance(flow, ShallowGranularFlow):
            raise ValueError(f"flow must be a ShallowGranularFlow (got {type(flow).__name__})")
        self._flow = flow
        self._interval = _checked_interval(interval)
        self._fields = _checked_fields(flow.grid, fields)
        self._crs = georeference_of(flow.grid).crs if crs is None else crs
        self._grid_mapping = crs_variable(self._crs)  # checks it early
        self._path = None if path is None else os.fspath(path)
        self._working = None if path is None else self._path + ".working"
        self._publish_frames = bool(publish_frames)
        self._open = None  # the working copy, open between frames
        self._end = None  # how the run ended (see mark_end)
        self._drop_working_copy()  # one left by a killed run is not this recording's
        self._next = 1  # index k of the next output time t0 + k * interval
        self._times = []
        self._frames = {field: [] for field in self._fields}
        self._series = {name: [] for name in run_series(flow)}

    @classmethod
    def resume(cls, flow, path, *, publish_frames=True):
        """Continue recording into the file of an interrupted run.

        ``flow`` must be the run's component brought back to a time of the
        run, with :func:`~landlab_granularflow.io.checkpoint.read_checkpoint`. The frames of
        the file up to that time are kept (later ones, written after the
        checkpoint, are dropped: the run computes them again) and the
        recorder goes on with the file's interval, fields and CRS, writing
        to ``path`` as a recorder made with ``path=`` does. A run resumed
        this way gives the same file as one that was never interrupted.
        With entrainment, the recording must have started on the bed of
        the component's grid now or on the DEM it was made on
        (:attr:`~ShallowGranularFlow.initial_elevation`).

        Parameters
        ----------
        flow : ShallowGranularFlow
            The component, at the time to continue from.
        path : str or os.PathLike
            The NetCDF file of the run (written with ``path=``).
        publish_frames : bool, optional
            As for a new recorder.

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
        interval = None if interval == "None" else interval
        recorder._configure(flow, interval, fields, crs, path, publish_frames)
        recorder._start = float(ds.attrs["recording_start_time"])
        recorder._released = float(ds.attrs["released_volume"])
        recorder._times = times[kept].tolist()
        recorder._elevation = ds["elevation"].values.copy()
        for field in fields:
            recorder._frames[field] = list(ds[variable_name(field)].values[kept])
        for name in recorder._series:
            recorder._series[name] = ds[name].values[kept].tolist()
        recorder._move_schedule_past(recorder._times[-1])
        missing = recorder.next_output_time()
        if missing is not None and missing < flow.elapsed_time:
            raise ValueError(
                f"{where}: it has no frame at {missing!r} s, an output time before the "
                f"component's time ({flow.elapsed_time!r} s)"
            )
        recorder._stream(publish=True)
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

    def record_if_due(self):
        """Add a frame if the component is on the next output time and it has none yet.

        The callback for :func:`~landlab_granularflow.driver.advance` on a
        run whose stops are not all output times (see :meth:`stops`).

        Returns
        -------
        float or None
            Time of the frame, s (None: no frame was taken).
        """
        now = self._flow.elapsed_time
        if self._times[-1] < now and now == self.next_output_time():
            self._sample()
            return now
        return None

    def stops(self, end):
        """The times a run from now to ``end`` stops at: its output times, then ``end``.

        The recorder's output times after the component's time up to
        ``end``, and ``end`` itself unless it is one of them (see
        :func:`~landlab_granularflow.driver.output_times`, which also moves
        an ``end`` within 1e-9 intervals of an output time onto it).

        Parameters
        ----------
        end : float
            Simulated time at which the run ends, s.

        Returns
        -------
        list of float
            Increasing times, s, for :func:`~landlab_granularflow.driver.advance`.

        Examples
        --------
        >>> from landlab import RasterModelGrid
        >>> from landlab_granularflow import ShallowGranularFlow
        >>> grid = RasterModelGrid((4, 5))
        >>> _ = grid.add_zeros("topographic__elevation", at="node")
        >>> _ = grid.add_zeros("granular_flow__depth", at="node")
        >>> recorder = Recorder(ShallowGranularFlow(grid), interval=0.1)
        >>> recorder.stops(0.3), recorder.stops(0.25)
        ([0.1, 0.2, 0.30000000000000004], [0.1, 0.2, 0.25])
        """
        return output_times(
            end, self._interval, start=self._start, now=self._flow.elapsed_time, first=self._next
        )

    def run(self, duration, *, sample_end=False):
        """Advance the component by ``duration`` s, recording every output time.

        The component is advanced with
        :func:`~landlab_granularflow.driver.advance` to each output time in
        ``(now, now + duration]``, where a frame is taken, and to the end
        (see :meth:`stops`). Without an interval, or with
        ``sample_end=True``, the end of the run is recorded as well. It
        goes on when the component comes to rest.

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
        self.record_if_due()
        end = snapped_end(self._flow.elapsed_time + duration, self._interval, self._start)
        advance(self._flow, self.stops(end), callback=self.record_if_due, stop=None)
        if self._times[-1] < end and (sample_end or self._interval is None):
            self._sample()

    def to_dataset(self):
        """The run as an :class:`xarray.Dataset` (see :mod:`~landlab_granularflow.io.schema`).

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
        data_vars.update(series_variables(self._series))
        data_vars.update(map_variables(grid, mapping, self._elevation))
        data_vars.update(
            parameter_variables(
                self._flow.parameters, self._flow.parameter_units, grid.shape, mapping
            )
        )
        if crs is not None:
            data_vars["crs"] = crs
        coords = coordinates(grid, self.times, geographic=is_geographic(self._crs))
        return xr.Dataset(data_vars, coords=coords, attrs=self._global_attrs())

    def to_netcdf(self, path, *, complevel=COMPLEVEL):
        """Write :meth:`to_dataset` to a NetCDF-4 file with :func:`write_run`.

        Returns
        -------
        str
            The path written.
        """
        return write_run(self.to_dataset(), path, complevel=complevel)

    def mark_end(self, criteria):
        """Record in the file's attributes that the run ended now, and why.

        Parameters
        ----------
        criteria : StopCriteria
            The criteria the run was given.

        Returns
        -------
        dict
            The attributes: ``end_reason`` (see
            :meth:`~landlab_granularflow.stopping.StopCriteria.end_reason`),
            ``end_time`` (s), ``stop_criteria`` (in words), ``moving_volume``
            (m^3) and ``moving_max_speed`` (m/s).
        """
        volume, speed = self._flow.moving_material()
        self._end = {
            "end_reason": criteria.end_reason(self._flow),
            "end_time": self._flow.elapsed_time,
            "stop_criteria": criteria.describe(),
            "moving_volume": volume,
            "moving_max_speed": speed,
        }
        return dict(self._end)

    def publish(self):
        """Publish the frames recorded so far at :attr:`path` (see the module docstring).

        The hazard maps, volumes and attributes are those of the component
        now. Without a path, nothing is written.
        """
        if self._path is None:
            return
        self._finish_working_copy()
        replace_atomically(self._path, lambda partial: shutil.copyfile(self._working, partial))

    def close(self):
        """Write the final file to :attr:`path`; the working copy becomes it.

        The final file holds what :meth:`to_netcdf` writes (the hazard maps
        and volumes of the component now). Frames recorded afterwards are
        streamed again. Without a path, nothing is written.

        Returns
        -------
        str or None
            The path written.
        """
        if self._path is None:
            return None
        if not os.path.exists(self._working):
            write_run(self.to_dataset(), self._working)
        self._finish_working_copy()
        os.replace(self._working, self._path)
        return self._path

    def __enter__(self):
        return self

    def __exit__(self, kind, error, traceback):
        """Close on success; after an error publish the frames recorded and drop the copy.

        After an interrupt (``KeyboardInterrupt``, say) the working copy may
        be half written: the file keeps the last frame published instead.
        """
        if kind is None:
            self.close()
            return
        if issubclass(kind, Exception) and self._path is not None:
            self.publish()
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
        sampled = [(self._frames[field], grid.at_node[field].reshape(grid.shape).copy())
                   for field in self._fields]  # fmt: skip
        series = run_series(self._flow)
        sampled += [(self._series[name], value) for name, value in series.items()]
        for frames, value in sampled:
            if replace:
                frames[-1] = value
            else:
                frames.append(value)
        if not replace:
            self._times.append(time)
        self._move_schedule_past(time)
        if self._path is not None:
            self._stream(publish=self._publish_frames)

    def _drop_working_copy(self):
        if self._open is not None:
            self._open.close()
            self._open = None
        if self._working is not None:
            Path(self._working).unlink(missing_ok=True)

    def _stream(self, publish):
        """Put the last frame into the working copy; publish the copy at :attr:`path` if asked."""
        if self._open is not None or os.path.exists(self._working):
            self._append_last_frame()
        else:
            write_run(self.to_dataset(), self._working)
        if publish:
            self.publish()

    def _append_last_frame(self):
        """Write the last frame and its series into the working copy (opened if closed)."""
        nc = self._working_copy()
        index = len(self._times) - 1
        nc["time"][index] = self._times[index]
        for field in self._fields:
            nc[variable_name(field)][index] = self._frames[field][index]
        for name, values in self._series.items():
            nc[name][index] = values[index]

    def _working_copy(self):
        """The working copy, opened to be appended to if it is closed."""
        if self._open is None:
            self._open = netCDF4.Dataset(self._working, "a")
        return self._open

    def _finish_working_copy(self):
        """Write the maps and attributes of now into the working copy, and close it."""
        nc, self._open = self._working_copy(), None
        with nc:
            for name, (_, values, _) in map_variables(self._flow.grid, {}, self._elevation).items():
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

    def _global_attrs(self):
        return global_attributes(
            self._flow,
            recording_start_time=self._start,
            output_interval=self._interval,
            released_volume=self._released,
            end=self._end,
        )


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
    once = set(HAZARD_VARIABLES.values()) | {ELEVATION_FIELD}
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
    recorded = empty_grid(ds)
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
    # With entrainment the bed has been lowered since the recording started.
    dems = [grid.at_node[ELEVATION_FIELD], flow.initial_elevation]
    if not any(dem is not None and np.array_equal(ds["elevation"].values.ravel(), dem)
               for dem in dems):  # fmt: skip
        raise ValueError(f"{where}: it was recorded on another DEM ({ELEVATION_FIELD} differs)")
    missing = [name for name in run_series(flow) if name not in ds]
    if missing:
        raise ValueError(f"{where}: it has no series {missing} to continue")
    expected = parameter_attributes(flow.parameters, grid.shape)
    found = {name: value for name, value in ds.attrs.items() if name.startswith(PARAMETER_PREFIX)}
    differ = [name for name in sorted(expected.keys() | found.keys())
              if expected.get(name) != found.get(name)]  # fmt: skip
    arrays = parameter_variables(flow.parameters, flow.parameter_units, grid.shape, {})
    for name, (_, values, _) in arrays.items():
        if name not in ds or not np.array_equal(ds[name].values, values):
            differ.append(name)
    if differ:
        raise ValueError(
            f"{where}: it was recorded with other parameters than the component's: "
            f"{', '.join(differ)}"
        )
