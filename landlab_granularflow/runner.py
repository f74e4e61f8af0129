"""Runs described by a TOML file: DEM, release, model and output in one place.

The ``granularflow run CONFIG.toml`` job. A configuration has five tables;
paths are relative to the file::

    [dem]
    path = "dem.asc"              # ESRI ASCII, GeoTIFF (.tif) or NetCDF (.nc)
    # format = "netcdf"           # when the suffix does not tell
    # variable = "elevation"      # NetCDF: the variable to read
    # band = 1                    # GeoTIFF: the band
    # nodata = "open"             # NoData cells let material leave; or "wall"
    # nodata_value = -9999.0      # a NoData value besides the file's own

    [release]                     # one of raster, polygon, mask
    polygon = "release.geojson"   # GeoJSON, shapefile, or [[x, y], ...]
    # raster = "thickness.asc"    # thickness on the DEM's grid, m
    # mask = "zone.asc"           # 0/1 on the DEM's grid (NoData: 0)
    thickness = 2.0               # m (polygon and mask)
    # thickness_attribute = "thickness"  # polygon: each polygon's own, m
    thickness_is = "bed_normal"   # or "vertical"

    [model]                       # keywords of ShallowGranularFlow
    rheology = "savage_hutter"    # or a table: {name = "mu_i", mu_s = 0.4}
    basal_friction_angle = 22.0   # a parameter of a law selected by name
    # cfl = 0.3                   # a numerical option (NumericalOptions)

    [run]
    duration = 120.0              # s, simulated: the latest end
    output_interval = 5.0         # s, between frames of the NetCDF file

    [run.stop]                    # end earlier, on the first that holds (default)
    rest = true                   # nothing moves
    kinetic_energy = 0.01         # below 1 % of its peak (false: not this one)
    # momentum = 0.01             # rho sum H |U| dA below 1 % of its peak

    [output]
    netcdf = "runout.nc"          # in the output folder
    maps = true                   # PNG hazard maps next to it
    # checkpoint_interval = 60.0  # s of wall time between checkpoints (0: every frame)

    # [entrainment]               # optional: bed entrainment (entrainment_table)
    # law = "hungr"               # growth_rate, ...; soil_depth = 2.0 (m) or a raster

NoData and NaN cells of the DEM are open boundary nodes by default: material
that reaches them leaves the grid, as it does through the grid's perimeter
(``nodata = "wall"`` makes them walls instead; see
:func:`~landlab_granularflow.io.read_dem`). A release polygon whose file
names a CRS must be in the DEM's. The summary tells how much material
left, by side of the grid and at NoData cells, and the main exits
(:mod:`landlab_granularflow.outflow`). :func:`load_config` checks everything before a run starts
(unknown tables and entries, and the type and range of every entry: a
``[model]`` entry must be a keyword of the component, a numerical option
(:class:`~landlab_granularflow.options.NumericalOptions`, passed on as the
component's ``options``) or a parameter that a selected law declares, of
the type of its default) and names the file, the
entry and what it must be; :func:`run` does the job and returns its summary.

When a run ends
---------------
A run ends at its ``duration`` or, earlier, at the internal step after
which a criterion of ``[run.stop]`` holds
(:class:`~landlab_granularflow.stopping.StopCriteria`; by default rest, or
the kinetic energy below 1 % of its peak, as AvaFrame's com1DFA ends its
runs; ``momentum = 0.01`` is MoT-Voellmy's criterion). ``stop_at_rest``
in ``[run]`` is an older spelling of ``[run.stop] rest``. The run's last
frame is taken there, and the summary and the NetCDF file's attributes
(``end_reason``, ``end_time``, ``moving_volume``, ``moving_max_speed``)
say why and when it ended and how much was still moving.

Output and restart
------------------
With an output folder, :func:`run` writes the NetCDF file frame by frame
(a :class:`~landlab_granularflow.io.Recorder` with a ``path``, advanced by
:func:`~landlab_granularflow.driver.advance` to each output time),
and publishes it at the start. Every ``checkpoint_interval`` seconds of
wall time (``[output]``, default 60; 0: at every frame) and at the end it
publishes the file with every frame so far and writes a checkpoint of the
component next to it
(:func:`~landlab_granularflow.io.checkpoint.write_checkpoint`,
``runout.checkpoint.nc`` for ``runout.nc``): doing both at every frame
would cost as much as the solver on a real path. A run that is killed
leaves the file of its last publication, and the checkpoint if one was
written; ``run(config, folder, resume=True)`` (on the command
line ``granularflow run CONFIG.toml --resume``) continues it from the
checkpoint, keeps the frames written up to it and appends the new ones. The
final file equals that of a run that was never interrupted (every variable
and time, bit for bit). Resume with the configuration of the interrupted
run; a longer ``duration`` extends a finished run. Without a checkpoint
the run starts from the beginning.
"""

import math
import time
import tomllib
import warnings
from dataclasses import dataclass
from dataclasses import field
from pathlib import Path

import numpy as np
from landlab import NodeStatus

from .component import ShallowGranularFlow
from .driver import advance
from .entrainment_table import check_entrainment_table
from .entrainment_table import entrainment_keywords
from .io.checkpoint import read_checkpoint
from .io.checkpoint import write_checkpoint
from .io.dem import FORMAT_OF_SUFFIX
from .io.dem import NODATA_MODES
from .io.dem import read_dem
from .io.dem import read_raster
from .io.recorder import Recorder
from .io.vector import ReprojectedWarning
from .model_table import ConfigError
from .model_table import build_component_keywords
from .model_table import is_number
from .outflow import OutflowTracker
from .outflow import open_nodes
from .outflow import outflow_by_edge
from .outflow import outflow_exits
from .release import THICKNESS_CONVENTIONS
from .release import release_from_mask
from .release import release_from_polygon
from .release import release_from_raster
from .stopping import DURATION
from .stopping import StopCriteria

#: Depth (m) that counts as deposit or as reached, for the summary.
DEPOSIT_DEPTH = 0.05
#: Ending of the checkpoint file that replaces the NetCDF file's ``.nc``.
CHECKPOINT_SUFFIX = ".checkpoint.nc"
#: Exits listed by :func:`format_summary`, the largest first.
LISTED_EXITS = 3
#: What the summary takes of the end that :meth:`~.io.Recorder.mark_end` records.
END_SUMMARY = ("end_reason", "stop_criteria", "moving_volume", "moving_max_speed")
#: Wall time between checkpoints by default, s.
CHECKPOINT_INTERVAL = 60.0

_RELEASE_KINDS = ("raster", "polygon", "mask")
_DEM_FORMATS = sorted(set(FORMAT_OF_SUFFIX.values()))
_MAPS = ("max_depth", "max_speed", "max_pressure", "arrival_time", "final_depth")


def _is_finite_number(value):
    return is_number(value) and math.isfinite(value)


def _is_polygon(value):
    if isinstance(value, str):
        return True
    return isinstance(value, list) and all(
        isinstance(vertex, list) and len(vertex) == 2 and all(map(_is_finite_number, vertex))
        for vertex in value
    )


#: What an entry of each kind must be: a test and the words of the message.
_KINDS = {
    "path": (lambda value: isinstance(value, str) and value != "", "a file path (a string)"),
    "text": (lambda value: isinstance(value, str), "a string"),
    "name": (lambda value: isinstance(value, str) and value != "", "a name (a string)"),
    "nodata": (lambda value: value in NODATA_MODES,
               f"one of {list(NODATA_MODES)} (a NoData value goes in nodata_value)"),
    "format": (lambda value: value in _DEM_FORMATS, f"one of {_DEM_FORMATS}"),
    "band": (lambda value: isinstance(value, int) and not isinstance(value, bool) and value >= 1,
             "a band number, an integer >= 1"),
    "number": (_is_finite_number, "a finite number"),
    "seconds": (lambda value: _is_finite_number(value) and value > 0.0,
                "positive: a number of seconds > 0"),
    "thickness": (lambda value: _is_finite_number(value) and value >= 0.0,
                  "a thickness in m, a number >= 0"),
    "convention": (lambda value: value in THICKNESS_CONVENTIONS,
                   f"one of {list(THICKNESS_CONVENTIONS)}"),
    "polygon": (_is_polygon, "a polygon file (a string) or a list of [x, y] vertices"),
    "boolean": (lambda value: isinstance(value, bool), "true or false"),
    "wall_seconds": (lambda value: _is_finite_number(value) and value >= 0.0,
                     "a number of seconds of wall time >= 0"),
    "criteria": (lambda value: isinstance(value, dict),
                 "a table of stop criteria ([run.stop])"),
}  # fmt: skip
#: The entries of each table and their kinds; [model] is checked against the component.
_SECTIONS = {
    "dem": {"path": "path", "format": "format", "variable": "text", "band": "band",
            "nodata": "nodata", "nodata_value": "number"},
    "release": {"raster": "path", "polygon": "polygon", "mask": "path",
                "thickness": "thickness", "thickness_attribute": "name",
                "thickness_is": "convention"},
    "model": None,
    "run": {"duration": "seconds", "output_interval": "seconds", "stop_at_rest": "boolean",
            "stop": "criteria"},
    "output": {"netcdf": "path", "maps": "boolean", "checkpoint_interval": "wall_seconds"},
    "ensemble": None,  # read and checked by landlab_granularflow.ensemble
    "entrainment": None,  # checked by landlab_granularflow.entrainment_table
}  # fmt: skip


#: Exit status of the command line for input it cannot run.
BAD_INPUT = 2


@dataclass
class RunConfig:
    """A checked run configuration (see the module docstring for the file).

    Attributes
    ----------
    dem : dict
        ``path`` (a Path) and the reader's keywords.
    release : dict
        One of ``raster``, ``polygon``, ``mask`` and its keywords.
    model : dict
        Keywords of :class:`ShallowGranularFlow`.
    duration, output_interval : float
        Simulated seconds.
    stop : StopCriteria
        The criteria that end the run before its duration.
    netcdf : str
        File name of the NetCDF output, in the output folder.
    maps : bool
        Also write PNG hazard maps.
    checkpoint_interval : float
        Wall time between checkpoints, s (0: at every frame).
    entrainment : dict
        The checked ``[entrainment]`` table (:mod:`~landlab_granularflow.entrainment_table`).
    """

    dem: dict
    release: dict
    model: dict = field(default_factory=dict)
    duration: float = 60.0
    output_interval: float = 5.0
    stop: StopCriteria = field(default_factory=StopCriteria)
    netcdf: str = "runout.nc"
    maps: bool = True
    checkpoint_interval: float = CHECKPOINT_INTERVAL
    entrainment: dict = field(default_factory=dict)


def load_config(path, **overrides):
    """Read and check a TOML run configuration.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.toml`` file.
    **overrides
        Values that replace those of the ``[run]`` table (``duration=10``);
        ``stop``, a table, replaces the criteria it names in ``[run.stop]``.

    Returns
    -------
    RunConfig

    Raises
    ------
    ConfigError
        For a missing or unreadable file, an unknown table or entry, a
        missing DEM or release, or a value of the wrong type or range.

    Examples
    --------
    >>> from landlab_granularflow.demo import DEMO_CONFIG
    >>> config = load_config(DEMO_CONFIG, duration=10.0)
    >>> config.dem["path"].name, config.release["thickness_is"], config.duration
    ('demo_slope.asc', 'bed_normal', 10.0)
    >>> load_config(DEMO_CONFIG, duration="ten")
    Traceback (most recent call last):
    ...
    landlab_granularflow.model_table.ConfigError: '...demo.toml': [run] duration must be ...
    """
    path = Path(path)
    try:
        with open(path, "rb") as stream:
            table = tomllib.load(stream)
    except OSError as error:
        raise ConfigError(f"cannot read the configuration {str(path)!r}: {error}") from None
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{str(path)!r} is not valid TOML: {error}") from None
    if overrides:
        run_table = table.get("run", {})
        stop = overrides.pop("stop", None)
        if stop is not None and isinstance(run_table.get("stop", {}), dict):
            overrides["stop"] = {**run_table.get("stop", {}), **stop}
        table["run"] = {**run_table, **overrides}
    _check_entries(table, path)
    folder = path.parent
    dem = dict(table.get("dem", {}))
    if "path" not in dem:
        raise ConfigError(f"{str(path)!r}: [dem] needs a path to the DEM file")
    dem["path"] = folder / dem["path"]
    release = _release_table(table.get("release", {}), folder, path)
    run_table = table.get("run", {})
    output = table.get("output", {})
    config = RunConfig(
        dem=dem,
        release=release,
        model=dict(table.get("model", {})),
        duration=float(run_table.get("duration", RunConfig.duration)),
        output_interval=float(run_table.get("output_interval", RunConfig.output_interval)),
        stop=_stop_criteria(run_table, path),
        netcdf=output.get("netcdf", RunConfig.netcdf),
        maps=output.get("maps", RunConfig.maps),
        checkpoint_interval=float(output.get("checkpoint_interval", CHECKPOINT_INTERVAL)),
        entrainment=check_entrainment_table(table.get("entrainment"), folder, str(path)),
    )
    build_component_keywords(config.model, where=str(path))
    return config


def _check_entries(table, path):
    for section, entries in table.items():
        if section not in _SECTIONS:
            raise ConfigError(
                f"{str(path)!r}: unknown table [{section}]; the tables are {sorted(_SECTIONS)}"
            )
        kinds = _SECTIONS[section]
        if not isinstance(entries, dict):
            raise ConfigError(f"{str(path)!r}: {section} must be a table ([{section}])")
        if kinds is None:
            continue
        unknown = set(entries) - set(kinds)
        if unknown:
            raise ConfigError(
                f"{str(path)!r}: unknown entr{'y' if len(unknown) == 1 else 'ies'} "
                f"{sorted(unknown)} in [{section}]; allowed: {sorted(kinds)}"
            )
        for entry, value in entries.items():
            valid, description = _KINDS[kinds[entry]]
            if not valid(value):
                raise ConfigError(
                    f"{str(path)!r}: [{section}] {entry} must be {description} (got {value!r})"
                )


def _stop_criteria(run_table, path):
    """The criteria of ``[run.stop]``, or of the older ``stop_at_rest``."""
    table = dict(run_table.get("stop", {}))
    if "stop_at_rest" in run_table:
        if "rest" in table:
            raise ConfigError(
                f"{str(path)!r}: [run] stop_at_rest and [run.stop] rest say the same; give one"
            )
        table["rest"] = run_table["stop_at_rest"]
    try:
        return StopCriteria.from_table(table, where=f"{str(path)!r}: [run.stop]")
    except ValueError as error:
        raise ConfigError(str(error)) from None


def _release_table(release, folder, path):
    kinds = [kind for kind in _RELEASE_KINDS if kind in release]
    if len(kinds) != 1:
        raise ConfigError(
            f"{str(path)!r}: [release] needs exactly one of {list(_RELEASE_KINDS)} "
            f"(got {kinds or 'none'})"
        )
    kind = kinds[0]
    release = dict(release)
    if "thickness_attribute" in release:
        if kind != "polygon":
            raise ConfigError(
                f"{str(path)!r}: [release] thickness_attribute is for a polygon, not a {kind}"
            )
        if "thickness" in release:
            raise ConfigError(
                f"{str(path)!r}: [release] takes a thickness or a thickness_attribute, not both"
            )
    elif kind != "raster" and "thickness" not in release:
        raise ConfigError(
            f"{str(path)!r}: [release] with a {kind} needs a thickness, m"
            + (" (or a thickness_attribute)" if kind == "polygon" else "")
        )
    release.setdefault("thickness_is", "bed_normal")
    if isinstance(release[kind], str):
        release[kind] = folder / release[kind]
    return release


def build_run(config):
    """The grid and the component of a configuration, release placed.

    Returns
    -------
    grid : RasterModelGrid
    flow : ShallowGranularFlow
    released : float
        Released volume, m^3.
    """
    dem = dict(config.dem)
    path = dem.pop("path")
    grid = read_dem(path, fmt=dem.pop("format", None), **dem)
    release = config.release
    placement = {
        "thickness_is": release["thickness_is"],
        "reference_slope": config.model.get("reference_slope"),
    }
    if "raster" in release:
        released = release_from_raster(grid, release["raster"], **placement)
    elif "polygon" in release:
        released = release_from_polygon(
            grid,
            release["polygon"],
            release.get("thickness"),
            thickness_attribute=release.get("thickness_attribute"),
            **placement,
        )
    else:
        where = f"release mask {str(release['mask'])!r}"
        mask = read_raster(release["mask"]).at_nodes_of(grid, what=where)
        released = release_from_mask(grid, np.nan_to_num(mask), release["thickness"], **placement)
    erosion = entrainment_keywords(grid, config.entrainment)
    flow = ShallowGranularFlow(grid, **build_component_keywords(config.model), **erosion)
    return grid, flow, released


def checkpoint_path(netcdf):
    """The checkpoint written next to a run's NetCDF file.

    Examples
    --------
    >>> checkpoint_path(Path("out/runout.nc")).as_posix()
    'out/runout.checkpoint.nc'
    """
    netcdf = Path(netcdf)
    return netcdf.with_name(netcdf.stem + CHECKPOINT_SUFFIX)


def _built_with_reprojections(config):
    """:func:`build_run`, and the messages of the inputs it reprojected (for the summary).

    Other warnings go on as they came.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ReprojectedWarning)
        built = build_run(config)
    notes = []
    for warning in caught:
        if issubclass(warning.category, ReprojectedWarning):
            notes.append(str(warning.message))
        else:
            warnings.warn_explicit(warning.message, warning.category, warning.filename,
                                   warning.lineno)  # fmt: skip
    return (*built, notes)


def run(config, output_dir=None, *, progress=None, resume=False):
    """Run a configuration, write its outputs and return the summary.

    Parameters
    ----------
    config : RunConfig or path
        The run (a path is read with :func:`load_config`).
    output_dir : str or os.PathLike, optional
        Folder for the NetCDF file, its checkpoint and the maps (created);
        None writes nothing.
    progress : callable, optional
        Called as ``progress(elapsed, duration)`` after every output frame.
    resume : bool, optional
        Continue the interrupted run whose files are in ``output_dir`` (see
        "Output and restart" in the module docstring).

    Returns
    -------
    dict
        ``released``, ``deposited`` and ``outflow`` volumes (m^3) and
        ``volume_error`` (relative), ``runout_length`` (m, horizontal, from
        the highest released node to the farthest node of the deposit,
        depth > :data:`DEPOSIT_DEPTH`), ``drop_height`` (m, between the
        same nodes) and ``reach_angle`` (degrees), ``max_speed`` (m/s),
        ``closed_nodes`` (walls: the nodes without DEM data with
        ``nodata = "wall"``), ``open_inside`` (open nodes inside the
        perimeter: the nodes without DEM data otherwise), where the
        outflow left (``outflow_at_node``, ``outflow_by_edge`` and
        ``outflow_exits``, see :func:`summarize`), ``simulated_time``
        (s), ``at_rest`` (bool), ``came_to_rest`` (the simulated time from
        which nothing moved, s, or None), ``end_reason`` (the criterion
        that ended the run, see
        :meth:`~landlab_granularflow.stopping.StopCriteria.reason`, or
        ``"duration"``), ``stop_criteria`` (in words), ``moving_volume``
        and ``moving_max_speed`` (m^3 and m/s of the material still moving
        at the end), ``reprojected`` (a line for each input reprojected to
        the DEM's CRS, naming both CRSs), ``steps``, ``resumed_from`` (the
        time of the checkpoint the run continued from, s, or None),
        ``wall_time`` (s, of this call's simulation) and the ``files``
        written.

    Raises
    ------
    ValueError
        For bad input; with ``resume``, also for a checkpoint or NetCDF
        file that is not of this configuration.
    NumericalInstabilityError
        If the run breaks down; the NetCDF file holds the frames before.
    """
    if not isinstance(config, RunConfig):
        config = load_config(config)
    if resume and output_dir is None:
        raise ValueError("resume needs the output_dir of the interrupted run")
    grid, flow, released, reprojected = _built_with_reprojections(config)
    checkpoint = resumed_from = None
    if output_dir is None:
        recorder = Recorder(flow, interval=config.output_interval)
    else:
        folder = Path(output_dir)
        recorder, checkpoint, resumed = _recorder(flow, config, folder, resume)
        resumed_from = flow.elapsed_time if resumed else None
    tracker = OutflowTracker(flow)
    saved = [time.perf_counter()]  # wall time of the last checkpoint

    def save():
        recorder.publish()
        write_checkpoint(flow, checkpoint)
        saved[0] = time.perf_counter()

    if checkpoint is not None and not resumed:
        # A run killed before its first checkpoint leaves a file too. No
        # checkpoint yet: the film thickness is fixed by the first step, and
        # a resume from here would be a start again.
        recorder.publish()

    def at_stop():
        # The stops are the output times and the end; the end takes no frame.
        recorder.record_if_due()
        tracker.update()
        if checkpoint is not None and time.perf_counter() - saved[0] >= config.checkpoint_interval:
            save()
        if progress is not None:
            progress(flow.elapsed_time, config.duration)

    start = time.perf_counter()
    with recorder:
        stops = recorder.stops(config.duration)
        advance(flow, stops, callback=at_stop, stop=config.stop)
        if config.stop.end_reason(flow) != DURATION and recorder.times[-1] < flow.elapsed_time:
            recorder.record()  # the step a criterion ended the run at
        end = recorder.mark_end(config.stop)
        if checkpoint is not None:
            save()
        wall = time.perf_counter() - start
    summary = summarize(grid, flow, released, outflow_at_node=tracker.at_node)
    summary.update(wall_time=wall, at_rest=flow.at_rest, came_to_rest=flow.came_to_rest,
                   reprojected=reprojected, resumed_from=resumed_from, files=[],
                   **{name: end[name] for name in END_SUMMARY})  # fmt: skip
    if output_dir is not None:
        summary["files"] = [Path(recorder.path), checkpoint, *write_maps(recorder, folder, config)]
    return summary


def _recorder(flow, config, folder, resume):
    """The recorder that streams the run to ``folder``, and the run's checkpoint.

    With ``resume`` and a checkpoint in ``folder``, ``flow`` is brought back
    to the checkpoint and the recorder to the frames written up to it; else
    the run starts afresh (a checkpoint of an earlier run is removed).

    Returns
    -------
    recorder : Recorder
    checkpoint : Path
    resumed : bool
    """
    folder.mkdir(parents=True, exist_ok=True)
    netcdf = folder / config.netcdf
    checkpoint = checkpoint_path(netcdf)
    if not (resume and checkpoint.is_file()):
        checkpoint.unlink(missing_ok=True)
        recorder = Recorder(
            flow, interval=config.output_interval, path=netcdf, publish_frames=False
        )
        return recorder, checkpoint, False
    if not netcdf.is_file():
        raise ValueError(
            f"cannot resume from {str(checkpoint)!r}: the run's NetCDF file {str(netcdf)!r} "
            "is missing"
        )
    read_checkpoint(flow, checkpoint)
    return Recorder.resume(flow, netcdf, publish_frames=False), checkpoint, True


def summarize(grid, flow, released, *, outflow_at_node=None):
    """Volumes, runout and speed of a run (see :func:`run`).

    Parameters
    ----------
    grid : RasterModelGrid
        The run's grid.
    flow : ShallowGranularFlow
        The component.
    released : float
        Released volume, m^3.
    outflow_at_node : ndarray of float, optional
        Volume that left into each open node, m^3
        (:attr:`~landlab_granularflow.outflow.OutflowTracker.at_node`); with
        it, the summary also has ``outflow_at_node``, ``outflow_by_edge``
        (:func:`~landlab_granularflow.outflow.outflow_by_edge`) and
        ``outflow_exits`` (:func:`~landlab_granularflow.outflow.outflow_exits`).
    """
    depth = grid.at_node["granular_flow__depth"]
    z = grid.at_node["topographic__elevation"]
    inside = np.ones(grid.shape, dtype=bool)
    inside[[0, -1], :] = inside[:, [0, -1]] = False
    summary = {
        "released": released,
        "deposited": flow.total_volume,
        "entrained": flow.entrained_volume,
        "outflow": flow.volume_outflow,
        "max_speed": float(grid.at_node["granular_flow__max_speed"].max()),
        "closed_nodes": int(np.count_nonzero(grid.status_at_node == NodeStatus.CLOSED)),
        "open_inside": int(np.count_nonzero(open_nodes(grid) & inside.ravel())),
        "simulated_time": flow.elapsed_time,
        "steps": flow.substeps,
    }
    gained = released + summary["entrained"]  # what entrainment added is no error
    summary["volume_error"] = (
        abs(summary["deposited"] + summary["outflow"] - gained) / released if released else 0.0
    )
    source = grid.at_node["granular_flow__arrival_time"] == 0.0
    deposit = depth > DEPOSIT_DEPTH
    if np.any(source) and np.any(deposit):
        top = np.flatnonzero(source)[np.argmax(z[source])]
        distance = np.hypot(
            grid.x_of_node - grid.x_of_node[top], grid.y_of_node - grid.y_of_node[top]
        )
        toe = np.flatnonzero(deposit)[np.argmax(distance[deposit])]
        summary["runout_length"] = float(distance[toe])
        summary["drop_height"] = float(z[top] - z[toe])
        summary["reach_angle"] = float(
            np.degrees(np.arctan2(summary["drop_height"], summary["runout_length"]))
        )
    else:
        summary.update(runout_length=0.0, drop_height=0.0, reach_angle=float("nan"))
    if outflow_at_node is not None:
        summary.update(
            outflow_at_node=outflow_at_node,
            outflow_by_edge=outflow_by_edge(grid, outflow_at_node),
            outflow_exits=outflow_exits(grid, outflow_at_node),
        )
    return summary


def write_maps(recorder, folder, config):
    """Write the PNG hazard maps, if the configuration asks for them; return their paths."""
    if not config.maps:
        return []
    from .plot import save_hazard_maps

    return save_hazard_maps(recorder.to_dataset(), folder, _MAPS)


def format_summary(summary):
    """The summary as lines of text for the command line."""
    lines = [
        f"released {summary['released']:.6g} m3, deposited {summary['deposited']:.6g} m3, "
        f"out of the grid {summary['outflow']:.6g} m3 (balance error "
        f"{summary['volume_error']:.1e})",
        f"runout length {summary['runout_length']:.1f} m, drop height "
        f"{summary['drop_height']:.1f} m, reach angle {summary['reach_angle']:.1f} deg",
        f"maximum speed {summary['max_speed']:.2f} m/s",
        f"{summary['simulated_time']:g} s simulated in {summary['steps']} steps, "
        f"{summary['wall_time']:.1f} s wall time",
        _end_line(summary),
    ]
    lines += summary.get("reprojected", [])
    if summary["resumed_from"] is not None:
        lines.append(f"resumed from the checkpoint at t = {summary['resumed_from']:g} s")
    if summary["outflow"] > 0.0 and "outflow_by_edge" in summary:
        lines += _outflow_lines(summary)
    if summary["closed_nodes"]:
        lines.append(
            f"{summary['closed_nodes']} node(s) without DEM data (NoData or NaN) closed as walls"
        )
    if summary["open_inside"]:
        lines.append(
            f"{summary['open_inside']} open node(s) inside the grid's edges (DEM cells "
            "without data): material that reaches them leaves the grid"
        )
    lines += [f"wrote {path}" for path in summary["files"]]
    return lines


def _end_line(summary):
    """Why the run ended, and what still moved."""
    end = summary["end_reason"]
    why = {
        "rest": f"came to rest at t = {summary.get('came_to_rest') or 0.0:g} s",
        "kinetic_energy": "its kinetic energy fell below the stop fraction of its peak",
        "momentum": "its momentum fell below the stop fraction of its peak",
        DURATION: "it reached its duration",
    }[end]
    line = f"ended at t = {summary['simulated_time']:g} s: {why}"
    if summary["moving_volume"] > 0.0:
        line += (
            f"; still moving: {summary['moving_volume']:.4g} m3, at up to "
            f"{summary['moving_max_speed']:.2f} m/s"
        )
    return line + f" (stop criteria: {summary['stop_criteria']})"


def _outflow_lines(summary):
    """Where the outflow left: by edge, and the largest exits."""
    total = summary["outflow"]
    names = {"nodata": "at NoData cells"}
    edges = ", ".join(
        f"{volume:.6g} m3 ({volume / total:.0%}) {names.get(edge, f'{edge} edge')}"
        for edge, volume in summary["outflow_by_edge"].items()
        if volume > 0.0
    )
    lines = [f"left the grid: {edges}"]
    exits = summary["outflow_exits"]
    for exit_ in exits[:LISTED_EXITS]:
        lines.append(
            f"  exit of {exit_['volume']:.6g} m3 around x = {exit_['x']:.1f} m, "
            f"y = {exit_['y']:.1f} m ({exit_['nodes']} open node(s))"
        )
    if len(exits) > LISTED_EXITS:
        rest = sum(exit_["volume"] for exit_ in exits[LISTED_EXITS:])
        lines.append(f"  {len(exits) - LISTED_EXITS} smaller exit(s), {rest:.6g} m3 in all")
    return lines
