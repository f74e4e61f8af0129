"""Ensemble configuration files: a run configuration plus a checked ``[ensemble]`` table."""

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from .. import runner
from .distributions import unknown
from .members import Ensemble


@dataclass
class EnsembleConfig:
    """An ensemble read from a configuration file, and how to run and report it.

    Attributes
    ----------
    ensemble : Ensemble
    workers : int
        Workers of the LocalCluster; 0 runs the members in this process.
    netcdf : str
        File name of the ensemble's NetCDF file, in the output folder.
    maps : bool
        Also write PNG exceedance maps.
    depth_thresholds, pressure_thresholds : tuple of float
        ``h*`` (m) and ``p*`` (Pa) of the exceedance maps.
    arrival_quantiles, runout_quantiles : tuple of float
        Quantiles of the arrival time and the runout length.
    """

    ensemble: Ensemble
    workers: int = 2
    netcdf: str = "ensemble.nc"
    maps: bool = True
    depth_thresholds: tuple = (0.1, 0.5, 1.0)
    pressure_thresholds: tuple = (1e4, 1e5, 1e6)
    arrival_quantiles: tuple = (0.1, 0.5, 0.9)
    runout_quantiles: tuple = (0.05, 0.5, 0.95)

    @property
    def statistics(self):
        """The keywords of :func:`add_statistics`."""
        return {name: getattr(self, name) for name in _STATISTICS}


_STATISTICS = ("depth_thresholds", "pressure_thresholds", "arrival_quantiles", "runout_quantiles")
_ENSEMBLE_ENTRIES = {
    "members", "seed", "workers", "netcdf", "maps", "depth_thresholds", "pressure_thresholds",
    "arrival_quantiles", "runout_quantiles", "parameters", "releases", "member",
}  # fmt: skip


def load_ensemble(path, *, size=None, seed=None, workers=None, **overrides):
    """Read and check an ensemble configuration: a run configuration plus ``[ensemble]``.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.toml`` file (see ``docs/ensembles.md``).
    size, seed, workers : int, optional
        Replace ``members``, ``seed`` and ``workers`` of ``[ensemble]``.
    **overrides
        Replace entries of ``[run]`` (``duration=10.0``), as for
        :func:`~landlab_granularflow.runner.load_config`.

    Returns
    -------
    EnsembleConfig

    Raises
    ------
    ConfigError
        For anything :func:`~landlab_granularflow.runner.load_config`
        rejects, a missing or malformed ``[ensemble]`` table, an unknown
        entry, parameter or distribution.
    """
    path = Path(path)
    base = runner.load_config(path, **overrides)
    with open(path, "rb") as stream:
        table = tomllib.load(stream).get("ensemble")
    where = f"{str(path)!r}: [ensemble]"
    if not isinstance(table, dict):
        raise runner.ConfigError(f"{str(path)!r} has no [ensemble] table (see the ensemble docs)")
    if set(table) - _ENSEMBLE_ENTRIES:
        raise runner.ConfigError(f"{where}: {unknown(table, _ENSEMBLE_ENTRIES)}")
    releases = {
        name: _release_alternative(release, name, path)
        for name, release in _table(table, "releases", where).items()
    }
    seed = table.get("seed", 0) if seed is None else seed
    try:
        if "member" in table:
            if "parameters" in table or "members" in table or size is not None:
                raise ValueError(
                    "[[ensemble.member]] lists the members: leave out members and "
                    "[ensemble.parameters] (and --members)"
                )
            if not isinstance(table["member"], list):
                raise ValueError("member must be a list of tables ([[ensemble.member]])")
            ensemble = Ensemble(base, members=table["member"], releases=releases)
        else:
            size = table.get("members") if size is None else size
            if size is None:
                raise ValueError("members (the number of members) is missing")
            parameters = _table(table, "parameters", where)
            ensemble = Ensemble(base, parameters, size=size, seed=seed, releases=releases)
        settings = EnsembleConfig(
            ensemble=ensemble,
            workers=_count(table.get("workers", 2) if workers is None else workers, "workers"),
            netcdf=str(table.get("netcdf", "ensemble.nc")),
            maps=bool(table.get("maps", True)),
            **{name: _numbers(table[name], name) for name in _STATISTICS if name in table},
        )
    except runner.ConfigError:
        raise
    except ValueError as error:
        raise runner.ConfigError(f"{where}: {error}") from None
    return settings


def _release_alternative(release, name, path):
    """An alternative release table, checked and resolved as runner does ``[release]``."""
    where = f"[ensemble.releases.{name}]"
    if not isinstance(release, dict):
        raise runner.ConfigError(f"{str(path)!r}: {where} must be a table like [release]")
    try:
        runner._check_entries({"release": release}, path)
        return runner._release_table(release, path.parent, path)
    except runner.ConfigError as error:
        raise runner.ConfigError(str(error).replace("[release]", where)) from None


def _table(table, name, where):
    value = table.get(name, {})
    if not isinstance(value, dict):
        raise runner.ConfigError(f"{where}: {name} must be a table ([ensemble.{name}])")
    return value


def _count(value, name):
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ValueError(f"{name} must be a non-negative integer (got {value!r})")
    return value


def _numbers(values, name):
    if not isinstance(values, list) or not all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in values
    ):
        raise ValueError(f"{name} must be a list of numbers (got {values!r})")
    return tuple(float(v) for v in values)
