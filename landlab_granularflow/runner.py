"""Runs described by a TOML file: DEM, release, model and output in one place.

The ``granularflow run CONFIG.toml`` job. A configuration has four tables;
paths are relative to the file::

    [dem]
    path = "dem.asc"              # ESRI ASCII, GeoTIFF (.tif) or NetCDF (.nc)
    # variable = "elevation"      # NetCDF: the variable to read

    [release]                     # one of raster, polygon, mask
    polygon = "release.geojson"   # GeoJSON, shapefile, or [[x, y], ...]
    thickness = 2.0               # m
    thickness_is = "bed_normal"   # or "vertical"

    [model]                       # keywords of ShallowGranularFlow
    rheology = "savage_hutter"    # or a table: {name = "mu_i", mu_s = 0.4}
    basal_friction_angle = 22.0

    [run]
    duration = 120.0              # s, simulated
    output_interval = 5.0         # s, between frames of the NetCDF file
    stop_at_rest = true           # end early once no material moves

    [output]
    netcdf = "runout.nc"          # in the output folder
    maps = true                   # PNG hazard maps next to it

:func:`load_config` checks everything before a run starts and names the bad
entry; :func:`run` does the job and returns its summary.
"""

import inspect
import math
import time
import tomllib
from dataclasses import dataclass
from dataclasses import field
from pathlib import Path

import numpy as np

from . import rheology as _rheology
from .component import ShallowGranularFlow
from .io.dem import read_dem
from .io.netcdf import Recorder
from .release import release_from_mask
from .release import release_from_polygon
from .release import release_from_raster

#: Depth (m) that counts as deposit or as reached, for the summary.
DEPOSIT_DEPTH = 0.05

_RELEASE_KINDS = ("raster", "polygon", "mask")
_SECTIONS = {
    "dem": {"path", "format", "variable", "band", "nodata"},
    "release": {"raster", "polygon", "mask", "thickness", "thickness_is"},
    "model": None,  # checked against the component's keywords
    "run": {"duration", "output_interval", "stop_at_rest"},
    "output": {"netcdf", "maps"},
}
_MAPS = ("max_depth", "max_speed", "max_pressure", "arrival_time", "final_depth")


class ConfigError(ValueError):
    """A configuration file that cannot be run; the message names the entry."""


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
    stop_at_rest : bool
        End once no material moves.
    netcdf : str
        File name of the NetCDF output, in the output folder.
    maps : bool
        Also write PNG hazard maps.
    """

    dem: dict
    release: dict
    model: dict = field(default_factory=dict)
    duration: float = 60.0
    output_interval: float = 5.0
    stop_at_rest: bool = True
    netcdf: str = "runout.nc"
    maps: bool = True


def load_config(path, **overrides):
    """Read and check a TOML run configuration.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.toml`` file.
    **overrides
        Values that replace those of the ``[run]`` table (``duration=10``).

    Returns
    -------
    RunConfig

    Raises
    ------
    ConfigError
        For a missing or unreadable file, an unknown table or entry, a
        missing DEM or release, or a value of the wrong kind.

    Examples
    --------
    >>> from landlab_granularflow.demo import DEMO_CONFIG
    >>> config = load_config(DEMO_CONFIG, duration=10.0)
    >>> config.dem["path"].name, config.release["thickness_is"], config.duration
    ('demo_slope.asc', 'bed_normal', 10.0)
    """
    path = Path(path)
    try:
        with open(path, "rb") as stream:
            table = tomllib.load(stream)
    except OSError as error:
        raise ConfigError(f"cannot read the configuration {str(path)!r}: {error}") from None
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{str(path)!r} is not valid TOML: {error}") from None
    _check_entries(table, path)
    folder = path.parent
    dem = dict(table.get("dem", {}))
    if "path" not in dem:
        raise ConfigError(f"{str(path)!r}: [dem] needs a path to the DEM file")
    dem["path"] = folder / dem["path"]
    release = _release_table(table.get("release", {}), folder, path)
    model = dict(table.get("model", {}))
    run_table = {**table.get("run", {}), **overrides}
    output = table.get("output", {})
    config = RunConfig(
        dem=dem,
        release=release,
        model=model,
        duration=_seconds(run_table, "duration", 60.0, path),
        output_interval=_seconds(run_table, "output_interval", 5.0, path),
        stop_at_rest=bool(run_table.get("stop_at_rest", True)),
        netcdf=str(output.get("netcdf", "runout.nc")),
        maps=bool(output.get("maps", True)),
    )
    build_component_keywords(config.model, where=str(path))
    return config


def _check_entries(table, path):
    for section, entries in table.items():
        if section not in _SECTIONS:
            raise ConfigError(
                f"{str(path)!r}: unknown table [{section}]; the tables are {sorted(_SECTIONS)}"
            )
        allowed = _SECTIONS[section]
        if not isinstance(entries, dict):
            raise ConfigError(f"{str(path)!r}: {section} must be a table ([{section}])")
        unknown = set(entries) - allowed if allowed is not None else set()
        if unknown:
            raise ConfigError(
                f"{str(path)!r}: unknown entr{'y' if len(unknown) == 1 else 'ies'} "
                f"{sorted(unknown)} in [{section}]; allowed: {sorted(allowed)}"
            )


def _release_table(release, folder, path):
    kinds = [kind for kind in _RELEASE_KINDS if kind in release]
    if len(kinds) != 1:
        raise ConfigError(
            f"{str(path)!r}: [release] needs exactly one of {list(_RELEASE_KINDS)} "
            f"(got {kinds or 'none'})"
        )
    kind = kinds[0]
    release = dict(release)
    if kind != "raster" and "thickness" not in release:
        raise ConfigError(f"{str(path)!r}: [release] with a {kind} needs a thickness, m")
    release.setdefault("thickness_is", "bed_normal")
    if isinstance(release[kind], str):
        release[kind] = folder / release[kind]
    return release


def _seconds(table, name, default, path):
    value = table.get(name, default)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{str(path)!r}: [run] {name} must be a number of seconds")
    if not math.isfinite(value) or value <= 0.0:
        raise ConfigError(f"{str(path)!r}: [run] {name} must be positive (got {value!r})")
    return float(value)


def build_component_keywords(model, *, where="the configuration"):
    """Turn a ``[model]`` table into keywords of :class:`ShallowGranularFlow`.

    ``rheology`` and ``basal_friction`` may be strings or tables with a
    ``name`` and the class's own parameters; tables become instances.

    Examples
    --------
    >>> keywords = build_component_keywords({"rheology": {"name": "hungr",
    ...     "loading_strain": 0.1}, "basal_friction_angle": 25.0})
    >>> type(keywords["rheology"]).__name__, keywords["basal_friction_angle"]
    ('Hungr', 25.0)
    >>> build_component_keywords({"friction": 20.0})
    Traceback (most recent call last):
    ...
    landlab_granularflow.runner.ConfigError: the configuration: unknown model keyword(s) ...
    """
    accepted = set(inspect.signature(ShallowGranularFlow).parameters) - {"grid"}
    unknown = set(model) - accepted
    if unknown:
        raise ConfigError(
            f"{where}: unknown model keyword(s) {sorted(unknown)}; "
            f"ShallowGranularFlow takes {sorted(accepted)}"
        )
    keywords = dict(model)
    for name, base in (
        ("rheology", _rheology.EarthPressure),
        ("basal_friction", _rheology.BasalFriction),
    ):
        choice = keywords.get(name)
        if isinstance(choice, dict):
            keywords[name] = _instance(choice, base, name, where)
    return keywords


def _instance(table, base, name, where):
    parameters = dict(table)
    law = parameters.pop("name", None)
    if law not in base.registry:
        raise ConfigError(
            f"{where}: [model] {name} needs a name, one of {sorted(base.registry)} "
            f"(got {law!r})"
        )
    try:
        return base.registry[law](**parameters)
    except TypeError as error:
        raise ConfigError(f"{where}: [model] {name} {law!r}: {error}") from None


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
    grid = read_dem(dem.pop("path"), **dem)
    release = dict(config.release)
    thickness_is = release.pop("thickness_is")
    reference_slope = config.model.get("reference_slope")
    if "raster" in release:
        released = release_from_raster(
            grid, release["raster"], thickness_is=thickness_is, reference_slope=reference_slope
        )
    elif "polygon" in release:
        released = release_from_polygon(
            grid, release["polygon"], release["thickness"], thickness_is=thickness_is,
            reference_slope=reference_slope,
        )  # fmt: skip
    else:
        released = release_from_mask(
            grid, release["mask"], release["thickness"], thickness_is=thickness_is,
            reference_slope=reference_slope,
        )  # fmt: skip
    flow = ShallowGranularFlow(grid, **build_component_keywords(config.model))
    return grid, flow, released


def run(config, output_dir=None, *, progress=None):
    """Run a configuration, write its outputs and return the summary.

    Parameters
    ----------
    config : RunConfig or path
        The run (a path is read with :func:`load_config`).
    output_dir : str or os.PathLike, optional
        Folder for the NetCDF file and the maps (created); None writes
        nothing.
    progress : callable, optional
        Called as ``progress(elapsed, duration)`` after every output frame.

    Returns
    -------
    dict
        ``released``, ``deposited`` and ``outflow`` volumes (m^3) and
        ``volume_error`` (relative), ``runout_length`` (m, horizontal, from
        the highest released node to the farthest node of the deposit,
        depth > :data:`DEPOSIT_DEPTH`), ``drop_height`` (m, between the
        same nodes) and ``reach_angle`` (degrees), ``max_speed`` (m/s),
        ``simulated_time`` (s), ``at_rest`` (bool), ``steps``,
        ``wall_time`` (s) and the ``files`` written.
    """
    if not isinstance(config, RunConfig):
        config = load_config(config)
    grid, flow, released = build_run(config)
    recorder = Recorder(flow, interval=config.output_interval)
    start = time.perf_counter()
    while flow.elapsed_time < config.duration:
        recorder.run(min(config.output_interval, config.duration - flow.elapsed_time))
        if progress is not None:
            progress(flow.elapsed_time, config.duration)
        if config.stop_at_rest and not is_moving(flow):
            break
    wall = time.perf_counter() - start
    summary = summarize(grid, flow, released)
    summary.update(wall_time=wall, at_rest=not is_moving(flow), files=[])
    if output_dir is not None:
        summary["files"] = write_outputs(recorder, Path(output_dir), config)
    return summary


def is_moving(flow):
    """True while material thicker than the film moves."""
    grid = flow.grid
    speed = np.hypot(grid.at_node["granular_flow__x_velocity"],
                     grid.at_node["granular_flow__y_velocity"])  # fmt: skip
    depth = grid.at_node["granular_flow__depth"]
    return bool(np.any((speed > 0.0) & (depth > (flow.film_thickness or 0.0))))


def summarize(grid, flow, released):
    """Volumes, runout and speed of a run (see :func:`run`)."""
    depth = grid.at_node["granular_flow__depth"]
    z = grid.at_node["topographic__elevation"]
    summary = {
        "released": released,
        "deposited": flow.total_volume,
        "outflow": flow.volume_outflow,
        "max_speed": float(grid.at_node["granular_flow__max_speed"].max()),
        "simulated_time": flow.elapsed_time,
        "steps": flow.substeps,
    }
    summary["volume_error"] = (
        abs(summary["deposited"] + summary["outflow"] - released) / released if released else 0.0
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
    return summary


def write_outputs(recorder, folder, config):
    """Write the NetCDF file and, if asked, PNG hazard maps; return their paths."""
    folder.mkdir(parents=True, exist_ok=True)
    written = [Path(recorder.to_netcdf(folder / config.netcdf))]
    if config.maps:
        from .plot import save_hazard_maps

        written += save_hazard_maps(recorder.to_dataset(), folder, _MAPS)
    return written


def format_summary(summary):
    """The summary as lines of text for the command line."""
    state = "at rest" if summary["at_rest"] else "still moving"
    lines = [
        f"released {summary['released']:.6g} m3, deposited {summary['deposited']:.6g} m3, "
        f"out of the grid {summary['outflow']:.6g} m3 (balance error "
        f"{summary['volume_error']:.1e})",
        f"runout length {summary['runout_length']:.1f} m, drop height "
        f"{summary['drop_height']:.1f} m, reach angle {summary['reach_angle']:.1f} deg",
        f"maximum speed {summary['max_speed']:.2f} m/s",
        f"{summary['simulated_time']:g} s simulated ({state}) "
        f"in {summary['steps']} steps, {summary['wall_time']:.1f} s wall time",
    ]
    lines += [f"wrote {path}" for path in summary["files"]]
    return lines
