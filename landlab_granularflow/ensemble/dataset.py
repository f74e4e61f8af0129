"""The dataset of an ensemble: the members' results in one xarray Dataset, and its NetCDF file."""

from datetime import UTC
from datetime import datetime

import numpy as np
import xarray as xr

from .. import runner
from ..io.netcdf import Recorder
from ..io.netcdf import read_run
from ..io.netcdf import write_run
from ..version import __version__
from .members import CHOICE_PARAMETERS
from .members import NUMERIC_PARAMETERS
from .members import label

#: Scalar summaries of each member, ``(member,)``: units and long name.
SUMMARY_VARIABLES = {
    "released": ("m3", "Released volume"),
    "deposited": ("m3", "Volume on the grid at the end of the run"),
    "outflow": ("m3", "Volume that left the grid through open boundaries"),
    "volume_error": ("1", "Relative error of the volume balance"),
    "runout_length": (
        "m",
        "Horizontal runout length, from the highest released node to the farthest "
        f"node of the deposit (depth > {runner.DEPOSIT_DEPTH:g} m)",
    ),
    "drop_height": ("m", "Drop height between the same two nodes"),
    "reach_angle": ("degree", "Reach angle, arctan(drop height / runout length)"),
    "peak_speed": ("m s-1", "Largest flow speed anywhere during the run"),
    "simulated_time": ("s", "Simulated time at the end of the run"),
    "wall_time": ("s", "Wall-clock time of the run"),
    "steps": ("1", "Number of internal time steps"),
    "at_rest": ("1", "Whether the material was at rest at the end"),
    "came_to_rest": ("s", "Simulated time from which nothing moved (NaN if still moving)"),
}


def base_dataset(config):
    """The base run's dataset at the start: coordinates, terrain and attributes."""
    _, flow, _ = runner.build_run(config)
    return Recorder(flow).to_dataset()


def combine(ensemble, base, results, maps):
    """The ensemble dataset of the members' results on the base run's dataset."""
    n = len(ensemble)
    shape = (base.sizes["y"], base.sizes["x"])
    ok = [i for i in range(n) if "error" not in results[i]]
    data_vars = {}
    for name in maps:
        stack = np.full((n, *shape), np.nan)
        for i in ok:
            stack[i] = results[i]["maps"][name]
        data_vars[name] = (("member", "y", "x"), stack, dict(base[name].attrs))
    data_vars["arrival_time"][2]["comment"] = (
        "NaN where the flow never arrived, and for a failed member"
    )
    for name, (units, long_name) in SUMMARY_VARIABLES.items():
        kind = bool if name == "at_rest" else int if name == "steps" else float
        blank = {bool: False, int: 0, float: np.nan}[kind]
        values = np.array(
            [results[i]["summary"][name] if i in ok else blank for i in range(n)], dtype=kind
        )
        attrs = {"units": units, "long_name": long_name}
        if kind is not float:
            attrs["comment"] = f"{blank} for a failed member"
        data_vars[name] = (("member",), values, attrs)
    data_vars["failed"] = (
        ("member",),
        np.array([i not in ok for i in range(n)]),
        {"long_name": "Whether the member's run raised an error", "units": "1"},
    )
    data_vars["error"] = (
        ("member",),
        np.array([results[i].get("error", "") for i in range(n)], dtype=str),
        {"long_name": "Error of a failed member (empty if it succeeded)"},
    )
    data_vars["end_reason"] = (
        ("member",),
        np.array([results[i]["summary"]["end_reason"] if i in ok else "" for i in range(n)],
                 dtype=str),
        {"long_name": "What ended the member's run: a stop criterion of stop_criteria, or "
                      "duration (empty for a failed member)"},
    )  # fmt: skip
    for name in ("elevation", "node_status", "crs"):
        if name in base:
            data_vars[name] = base[name]
    coords = {
        "member": ("member", np.arange(n), {"long_name": "Ensemble member", "units": "1"}),
        "x": base["x"],
        "y": base["y"],
        **_parameter_coordinates(ensemble),
    }
    return xr.Dataset(data_vars, coords=coords, attrs=_global_attrs(ensemble, base, n - len(ok)))


def _parameter_coordinates(ensemble):
    coords = {}
    distributions = ensemble.distributions or {}
    for name in ensemble.parameter_names:
        values = [member.parameters[name] for member in ensemble.members]
        if name in CHOICE_PARAMETERS:
            array = np.array([label(v) for v in values], dtype=str)
            attrs = {"long_name": CHOICE_PARAMETERS[name]}
        else:
            array = np.array(values, dtype=float)
            units, long_name = NUMERIC_PARAMETERS[name]
            attrs = {"units": units, "long_name": long_name}
        attrs["parameter"] = name
        attrs["distribution"] = repr(distributions[name]) if name in distributions else "listed"
        coords[name] = ("member", array, attrs)
    return coords


def _global_attrs(ensemble, base, n_failed):
    per_run = {"recording_start_time", "elapsed_time", "output_interval", "released_volume",
               "final_volume", "outflow_volume", "attribute_units", "history", "title"}  # fmt: skip
    attrs = {key: value for key, value in base.attrs.items() if key not in per_run}
    config = ensemble.base
    units = {"duration": "s", "output_interval": "s"}
    units.update({k: "m" for k in attrs if k.startswith("grid_")})
    sampling = (
        "listed members"
        if ensemble.seed is None
        else "inverse CDF of one uniform number per member and parameter, from "
        "numpy PCG64(SeedSequence(seed, spawn_key=(member, crc32(parameter name))))"
    )
    attrs.update(
        title="ShallowGranularFlow ensemble",
        history=f"{datetime.now(UTC):%Y-%m-%dT%H:%M:%SZ} made with "
        f"landlab_granularflow.ensemble {__version__}",
        ensemble_size=len(ensemble),
        members_failed=n_failed,
        seed="None" if ensemble.seed is None else ensemble.seed,
        sampling=sampling,
        varied_parameters=", ".join(ensemble.parameter_names),
        releases=", ".join(ensemble.releases),
        duration=config.duration,
        output_interval=config.output_interval,
        stop_criteria=config.stop.describe(),
        comment="parameter_* attributes are those of the base run; the varied parameters "
        "are coordinates along member",
        attribute_units="; ".join(f"{k}: {v}" for k, v in units.items()),
    )
    return attrs


def write_ensemble(ds, path, *, complevel=4):
    """Write an ensemble dataset to a compressed NetCDF-4 file.

    :func:`landlab_granularflow.io.netcdf.write_run` does it: numeric
    variables are zlib-compressed, strings (``error``, chosen laws and
    releases) stored as variable-length strings, and NaN (a failed member, a
    never-reached arrival time, an undefined quantile) stays NaN.

    Returns
    -------
    str
        The path written.
    """
    return write_run(ds, path, complevel=complevel)


def read_ensemble(path):
    """Read a file of :func:`write_ensemble` into memory (the file closed)."""
    return read_run(path)
