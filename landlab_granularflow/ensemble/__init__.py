"""Ensembles of runs: uncertain parameters, many members on Dask, probability maps.

An ensemble is a base run (a :class:`~landlab_granularflow.runner.RunConfig`)
and either distributions of a few of its parameters, sampled with a seed, or
an explicit list of members. :func:`run_ensemble` (on Dask) or
:func:`run_serial` (in this process) runs the members into one
:class:`xarray.Dataset` with a ``member`` dimension, from which
:func:`exceedance_probability`, :func:`arrival_time_quantiles` and
:func:`runout_distribution` make probabilistic hazard maps.

The user guide, with the parameters that can vary, the sampling, the
dataset, the statistics and the configuration file, is ``docs/ensembles.md``.
"""

from .command import MemberProgress
from .command import add_ensemble_arguments
from .command import ensemble_cli
from .command import format_ensemble_summary
from .command import main_ensemble
from .config import EnsembleConfig
from .config import load_ensemble
from .dataset import SUMMARY_VARIABLES
from .dataset import read_ensemble
from .dataset import write_ensemble
from .distributions import Choice
from .distributions import Distribution
from .distributions import LogNormal
from .distributions import Normal
from .distributions import Uniform
from .distributions import distribution_from_table
from .execution import MEMBER_MAPS
from .execution import WORKER_ENV
from .execution import local_cluster
from .execution import run_ensemble
from .execution import run_member
from .execution import run_serial
from .figures import plot_exceedance
from .figures import save_exceedance_maps
from .members import BASE_RELEASE
from .members import CHOICE_PARAMETERS
from .members import NUMERIC_PARAMETERS
from .members import Ensemble
from .members import Member
from .statistics import RunoutDistribution
from .statistics import add_statistics
from .statistics import arrival_time_quantiles
from .statistics import exceedance_probability
from .statistics import runout_distribution
from .statistics import succeeded

__all__ = [
    "BASE_RELEASE",
    "CHOICE_PARAMETERS",
    "MEMBER_MAPS",
    "NUMERIC_PARAMETERS",
    "SUMMARY_VARIABLES",
    "WORKER_ENV",
    "Choice",
    "Distribution",
    "Ensemble",
    "EnsembleConfig",
    "LogNormal",
    "Member",
    "MemberProgress",
    "Normal",
    "RunoutDistribution",
    "Uniform",
    "add_ensemble_arguments",
    "add_statistics",
    "arrival_time_quantiles",
    "distribution_from_table",
    "ensemble_cli",
    "exceedance_probability",
    "format_ensemble_summary",
    "load_ensemble",
    "local_cluster",
    "main_ensemble",
    "plot_exceedance",
    "read_ensemble",
    "run_ensemble",
    "run_member",
    "run_serial",
    "runout_distribution",
    "save_exceedance_maps",
    "succeeded",
    "write_ensemble",
]
