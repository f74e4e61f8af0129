r"""Ensembles of runs: uncertain parameters, many members on Dask, probability maps.

An ensemble is a base run (a :class:`~landlab_granularflow.runner.RunConfig`)
and either **distributions** of a few of its parameters, sampled with a seed,
or an **explicit list of members**. Each member is the base run with its own
parameter values. :func:`run_ensemble` runs the members on a Dask cluster
(a :class:`distributed.LocalCluster` of its own by default, or any
:class:`distributed.Client`), :func:`run_serial` in this process; both
return one :class:`xarray.Dataset` with a ``member`` dimension. From it,
:func:`exceedance_probability`, :func:`arrival_time_quantiles` and
:func:`runout_distribution` make probabilistic hazard maps and the
distribution of the runout length; :func:`add_statistics` stores them in the
dataset and :func:`write_ensemble` writes it to NetCDF.

Parameters that can vary
------------------------
=============================  ========  =======================================
name                           units     what it sets
=============================  ========  =======================================
``basal_friction_angle``       degree    ``[model] basal_friction_angle`` (and
                                         the entry of a ``basal_friction`` or
                                         ``rheology`` table whose law takes it)
``internal_friction_angle``    degree    ``[model] internal_friction_angle``
                                         (likewise)
``voellmy_xi``                 m s-2     ``[model] voellmy_xi`` (likewise)
``release_thickness_factor``   1         multiplies the release thickness of
                                         any release (raster, polygon, mask)
``release_thickness``          m         the ``thickness`` of a polygon or mask
                                         release (not a raster)
``release_volume``             m3        scales the release thickness so that
                                         the released volume is this
``release``                    (name)    the release area: ``"base"`` (the
                                         ``[release]`` table) or the name of an
                                         alternative release
``rheology``                   (name)    ``[model] rheology``: a name or a table
``basal_friction``             (name)    ``[model] basal_friction``: likewise
=============================  ========  =======================================

At most one of the three ``release_thickness*``/``release_volume``
parameters may vary. The last three take a :class:`Choice`; the numbers any
distribution. A member whose values the component rejects (a negative
``voellmy_xi`` from an unbounded normal, say) fails alone and is reported.

Sampling
--------
Member ``i`` draws its value of parameter ``name`` from its own stream,
``numpy.random.Generator(PCG64(SeedSequence(seed, spawn_key=(i,
crc32(name)))))``: one uniform number ``u`` in [0, 1) goes through the
inverse distribution function (:meth:`Distribution.quantile`, computed with
the standard library's :class:`statistics.NormalDist`). So the values of a
member depend only on the seed, the member's index and the parameter's name:
not on the number of workers, the order in which members run, the size of
the ensemble (the first 10 members of a 64-member ensemble are a 10-member
ensemble with the same seed) or the other parameters (adding one leaves the
others' values alone). The ``SeedSequence`` hashing and the PCG64 stream are
the same on every platform (NumPy keeps them stable across releases); the
inverse CDFs are double-precision arithmetic with ``math.log``, ``math.exp``,
``math.sqrt`` and, for bounds, ``math.erf``, which the usual C libraries
round alike. ``tests/test_ensemble.py`` pins sampled values of a seed.

The dataset
-----------
=========================  ==============  =====================================
variable                   dimensions      content
=========================  ==============  =====================================
``max_depth`` ...          (member, y, x)  the hazard maps of each member
                                           (``max_depth``, ``max_speed``,
                                           ``max_pressure``,
                                           ``max_momentum_flux``,
                                           ``arrival_time``) and its
                                           ``final_depth``; NaN for a failed
                                           member, ``arrival_time`` NaN where
                                           the flow never arrived
``runout_length`` ...      (member,)       the summary of each run (see
                                           :data:`SUMMARY_VARIABLES`)
``failed``, ``error``      (member,)       whether a member failed and why
                                           (``"ValueError: ..."``; ``""`` if
                                           it did not)
``elevation``              (y, x)          the DEM, m
``node_status``            (y, x)          Landlab's node status
=========================  ==============  =====================================

Coordinates: ``member`` (0, 1, ...), ``x`` and ``y`` (m) and one coordinate
along ``member`` per varied parameter, named after it, with its units and
the distribution it was drawn from. Every variable has ``units`` and
``long_name``; global attributes follow
:mod:`landlab_granularflow.io.netcdf` (``Conventions = "CF-1.8"``, the base
run's ``parameter_<name>`` values, the grid's spacing and origin) and add
the ensemble's size, seed and failures.

Statistics
----------
All three use only the members that succeeded (``failed`` false), and record
how many in ``members_used``:

* ``P(max_depth > h*)``: the fraction of those members whose ``max_depth``
  is strictly greater than ``h*`` at a node (likewise any other map).
* Arrival-time quantile ``q``: the earliest time by which at least a
  fraction ``q`` of the members have arrived at a node, a member that never
  arrives counting as arriving at +infinity (NumPy's ``inverted_cdf``
  quantile). It is NaN where fewer than that fraction ever arrive.
* Runout length: the values of the members, ascending, and quantiles with
  linear interpolation between them (NumPy's default).

:func:`add_statistics` stores them as ``max_depth_exceedance``
``(max_depth_threshold, y, x)``, ``max_pressure_exceedance``
``(max_pressure_threshold, y, x)``, ``arrival_time_quantile``
``(arrival_quantile, y, x)`` and ``runout_length_quantile``
``(runout_quantile,)``.

Configuration file
------------------
A run configuration (see :mod:`landlab_granularflow.runner`) plus an
``[ensemble]`` table; paths are relative to the file::

    [ensemble]
    members = 64                  # with [ensemble.parameters]
    seed = 2026
    workers = 2                   # LocalCluster workers; 0 runs in this process
    netcdf = "ensemble.nc"        # in the output folder
    maps = true                   # PNG exceedance maps next to it
    depth_thresholds = [0.1, 0.5, 1.0]          # h*, m
    pressure_thresholds = [1e4, 1e5, 1e6]       # p*, Pa
    arrival_quantiles = [0.1, 0.5, 0.9]
    runout_quantiles = [0.05, 0.5, 0.95]

    [ensemble.parameters]         # name = distribution
    basal_friction_angle = {distribution = "normal", mean = 22.0, std = 1.5, low = 18.0}
    release_thickness_factor = {distribution = "uniform", low = 0.7, high = 1.3}
    voellmy_xi = {distribution = "lognormal", median = 500.0, sigma = 0.4}
    release = ["base", "north"]   # a list is a choice of equal weights

    [ensemble.releases.north]     # an alternative release, like [release]
    polygon = "north.geojson"
    thickness = 1.5

Instead of ``members`` and ``[ensemble.parameters]``, members may be listed,
each with the same parameters::

    [[ensemble.member]]
    basal_friction_angle = 20.0
    rheology = "hydraulic"

    [[ensemble.member]]
    basal_friction_angle = 24.0
    rheology = {name = "savage_hutter", switch = "componentwise"}

Distributions are tables with ``distribution`` set to ``"uniform"`` (``low``,
``high``), ``"normal"`` (``mean``, ``std``, optional ``low``, ``high``),
``"lognormal"`` (``median`` or ``mu``, and ``sigma``, optional ``low``,
``high``) or ``"choice"`` (``values``, optional ``weights``); see the classes.

``granularflow ensemble CONFIG.toml`` (or ``python -m
landlab_granularflow.ensemble CONFIG.toml``) runs such a file with a
progress bar across members, prints a summary and writes the NetCDF file
(with the statistics) and the PNG maps into ``--output``.

Dask is an optional extra (``pip install "landlab-granularflow[dask]"``),
imported only by :func:`run_ensemble`. Every worker reads the DEM and
release files itself: on a cluster of other machines they must be at the
same paths there.
"""

import argparse
import bisect
import copy
import inspect
import logging
import math
import sys
import time
import tomllib
import uuid
import zlib
from dataclasses import dataclass
from datetime import UTC
from datetime import datetime
from pathlib import Path
from statistics import NormalDist
from typing import NamedTuple

import numpy as np
import xarray as xr

from . import rheology as _rheology
from . import runner
from .io.netcdf import HAZARD_VARIABLES
from .io.netcdf import Recorder
from .io.netcdf import read_run
from .io.netcdf import write_run
from .version import __version__

#: Maps each member returns, (y, x): the hazard maps and the final deposit.
MEMBER_MAPS = (*HAZARD_VARIABLES, "final_depth")
#: Numeric parameters: units and long name.
NUMERIC_PARAMETERS = {
    "basal_friction_angle": ("degree", "Basal friction angle"),
    "internal_friction_angle": ("degree", "Internal friction angle"),
    "voellmy_xi": ("m s-2", "Voellmy turbulence coefficient xi"),
    "release_thickness_factor": ("1", "Scale factor on the release thickness"),
    "release_thickness": ("m", "Release thickness of a polygon or mask release"),
    "release_volume": ("m3", "Released volume the release thickness is scaled to"),
}
#: Parameters chosen from a list: long name.
CHOICE_PARAMETERS = {
    "release": "Release area",
    "rheology": "Lateral stress closure (rheology)",
    "basal_friction": "Basal friction law",
}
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
#: Name of the base release in the ``release`` parameter.
BASE_RELEASE = "base"
#: Environment of the workers of the LocalCluster that :func:`run_ensemble` starts. A
#: worker may import numba before it applies these, so :func:`run_member` also sets
#: the numba threads itself (``numba.set_num_threads(1)`` during the run).
WORKER_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}

_RELEASE_SIZE = ("release_thickness_factor", "release_thickness", "release_volume")
_MODEL_NUMBERS = ("basal_friction_angle", "internal_friction_angle", "voellmy_xi")
_LAWS = {"rheology": _rheology.EarthPressure, "basal_friction": _rheology.BasalFriction}
_DASK_MISSING = (
    'running an ensemble on Dask needs the "dask" extra: '
    'pip install "landlab-granularflow[dask]" (or run it with run_serial / workers = 0)'
)
#: Open interval the inverse CDFs are evaluated on.
_P_LOW, _P_HIGH = 2.0**-60, 1.0 - 2.0**-53
_STANDARD = NormalDist()


# -- distributions -------------------------------------------------------------


class Distribution:
    """A distribution of one parameter, sampled through its inverse CDF.

    Subclasses define :meth:`quantile`; a value is ``quantile(u)`` for a
    uniform ``u`` in [0, 1) (see the module docstring, *Sampling*).
    """

    #: Attributes shown by ``repr``.
    _fields = ()

    def quantile(self, p):
        """The value below which a fraction ``p`` (in [0, 1)) of the distribution lies."""
        raise NotImplementedError

    def sample(self, size, seed=0, name="x"):
        """``size`` values as an ensemble of that seed would give parameter ``name``.

        Examples
        --------
        >>> Uniform(0.0, 10.0).sample(3, seed=1) == Uniform(0.0, 10.0).sample(3, seed=1)
        True
        """
        return [self.quantile(_uniform(seed, index, name)) for index in range(size)]

    def __eq__(self, other):
        return type(self) is type(other) and repr(self) == repr(other)

    def __hash__(self):
        return hash(repr(self))

    def __repr__(self):
        entries = ", ".join(
            f"{name}={getattr(self, name)!r}"
            for name in self._fields
            if getattr(self, name) is not None
        )
        return f"{type(self).__name__}({entries})"


class Uniform(Distribution):
    """Uniform between ``low`` and ``high``.

    Examples
    --------
    >>> Uniform(20.0, 24.0).quantile(0.25)
    21.0
    >>> Uniform(2.0, 1.0)
    Traceback (most recent call last):
    ...
    ValueError: Uniform: low must be below high (got low=2.0, high=1.0)
    """

    _fields = ("low", "high")

    def __init__(self, low, high):
        self.low = _finite(low, "Uniform: low")
        self.high = _finite(high, "Uniform: high")
        if not self.low < self.high:
            raise ValueError(f"Uniform: low must be below high (got low={low!r}, high={high!r})")

    def quantile(self, p):
        return min(self.low + p * (self.high - self.low), self.high)


class Normal(Distribution):
    """Normal of ``mean`` and standard deviation ``std``, optionally truncated.

    With bounds, the distribution is the normal restricted to
    ``[low, high]`` (truncated, not clipped: no value piles up on a bound).

    Examples
    --------
    >>> round(Normal(22.0, 2.0).quantile(0.5), 12)
    22.0
    >>> round(Normal(22.0, 2.0).quantile(0.8413447460685429), 9)
    24.0
    >>> value = Normal(22.0, 2.0, low=21.0, high=23.0).quantile(0.999)
    >>> 21.0 <= value <= 23.0
    True
    >>> Normal(22.0, 0.0)
    Traceback (most recent call last):
    ...
    ValueError: Normal: std must be a positive number (got 0.0)
    """

    _fields = ("mean", "std", "low", "high")

    def __init__(self, mean, std, *, low=None, high=None):
        self.mean = _finite(mean, "Normal: mean")
        self.std = _positive(std, "Normal: std")
        self.low, self.high, self._range = _truncation(
            "Normal", low, high, lambda x: (x - self.mean) / self.std
        )

    def quantile(self, p):
        z = _truncated_standard_quantile(p, self._range)
        return _clipped(self.mean + self.std * z, self.low, self.high)


class LogNormal(Distribution):
    """Log-normal: ``log(value)`` is normal of mean ``mu`` and standard deviation ``sigma``.

    Give either ``mu`` or the ``median`` (``exp(mu)``), in the parameter's
    units. Optional bounds (> 0) truncate it.

    Examples
    --------
    >>> round(LogNormal(median=500.0, sigma=0.4).quantile(0.5), 9)
    500.0
    >>> LogNormal(sigma=0.4)
    Traceback (most recent call last):
    ...
    ValueError: LogNormal: give exactly one of mu and median (got mu=None, median=None)
    """

    _fields = ("mu", "median", "sigma", "low", "high")

    def __init__(self, mu=None, sigma=None, *, median=None, low=None, high=None):
        if (mu is None) == (median is None):
            raise ValueError(
                f"LogNormal: give exactly one of mu and median (got mu={mu!r}, median={median!r})"
            )
        self.mu = _finite(mu, "LogNormal: mu") if median is None else None
        self.median = _positive(median, "LogNormal: median") if median is not None else None
        self.sigma = _positive(sigma, "LogNormal: sigma")
        for bound, label in ((low, "low"), (high, "high")):
            if bound is not None:
                _positive(bound, f"LogNormal: {label}")
        location = self.mu if self.mu is not None else math.log(self.median)
        self._location = location
        self.low, self.high, self._range = _truncation(
            "LogNormal", low, high, lambda x: (math.log(x) - location) / self.sigma
        )

    def quantile(self, p):
        z = _truncated_standard_quantile(p, self._range)
        return _clipped(math.exp(self._location + self.sigma * z), self.low, self.high)


class Choice(Distribution):
    """One of ``values``, with probabilities proportional to ``weights`` (default equal).

    Values may be numbers, names (a rheology, a release area) or tables
    (``{"name": "hungr", "loading_strain": 0.1}``).

    Examples
    --------
    >>> choice = Choice(["savage_hutter", "hydraulic"], weights=[3, 1])
    >>> choice.quantile(0.7), choice.quantile(0.8)
    ('savage_hutter', 'hydraulic')
    >>> Choice([])
    Traceback (most recent call last):
    ...
    ValueError: Choice: values must be a non-empty list (got [])
    """

    def __init__(self, values, weights=None):
        if isinstance(values, (str, dict)) or not hasattr(values, "__len__") or not len(values):
            raise ValueError(f"Choice: values must be a non-empty list (got {values!r})")
        self.values = [copy.deepcopy(value) for value in values]
        if weights is None:
            weights = [1.0] * len(self.values)
        if isinstance(weights, str) or len(weights) != len(self.values):
            raise ValueError(
                f"Choice: weights must be a list of {len(self.values)} numbers, one per value "
                f"(got {weights!r})"
            )
        numbers = [_finite(w, "Choice: a weight") for w in weights]
        if any(w < 0.0 for w in numbers) or not sum(numbers) > 0.0:
            raise ValueError(f"Choice: weights must be >= 0 and not all 0 (got {weights!r})")
        self.weights = numbers
        total = sum(numbers)
        self._cumulative = [sum(numbers[: k + 1]) / total for k in range(len(numbers))]

    def quantile(self, p):
        k = bisect.bisect_right(self._cumulative, p)
        return copy.deepcopy(self.values[min(k, len(self.values) - 1)])

    def __repr__(self):
        return f"Choice({self.values!r}, weights={self.weights!r})"


_DISTRIBUTIONS = {"uniform": Uniform, "normal": Normal, "lognormal": LogNormal, "choice": Choice}


def distribution_from_table(table, where="a distribution"):
    """A :class:`Distribution` from a configuration table (or a list: a choice).

    Examples
    --------
    >>> distribution_from_table({"distribution": "normal", "mean": 22.0, "std": 1.5})
    Normal(mean=22.0, std=1.5)
    >>> distribution_from_table(["savage_hutter", "hydraulic"])
    Choice(['savage_hutter', 'hydraulic'], weights=[1.0, 1.0])
    >>> distribution_from_table({"distribution": "gamma"}, "basal_friction_angle")
    Traceback (most recent call last):
    ...
    ValueError: basal_friction_angle: distribution must be one of ['choice', ...] (got 'gamma')
    """
    if isinstance(table, Distribution):
        return table
    if isinstance(table, list):
        return Choice(table)
    if not isinstance(table, dict):
        raise ValueError(
            f"{where} must be a table with a distribution entry, or a list of choices "
            f"(got {table!r})"
        )
    entries = dict(table)
    kind = entries.pop("distribution", None)
    if kind not in _DISTRIBUTIONS:
        raise ValueError(
            f"{where}: distribution must be one of {sorted(_DISTRIBUTIONS)} (got {kind!r})"
        )
    cls = _DISTRIBUTIONS[kind]
    accepted = set(inspect.signature(cls).parameters)
    if set(entries) - accepted:
        raise ValueError(f"{where}: {_unknown(entries, accepted)} for a {kind} distribution")
    try:
        return cls(**entries)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{where}: {error}") from None


def _uniform(seed, index, name):
    """The uniform number in [0, 1) of member ``index`` for parameter ``name``."""
    sequence = np.random.SeedSequence(seed, spawn_key=(index, zlib.crc32(name.encode())))
    return float(np.random.default_rng(sequence).random())


def _finite(value, what):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{what} must be a number (got {value!r})")
    if not math.isfinite(value):
        raise ValueError(f"{what} must be finite (got {value!r})")
    return float(value)


def _positive(value, what):
    number = _finite(value, what) if value is not None else None
    if number is None or number <= 0.0:
        raise ValueError(f"{what} must be a positive number (got {value!r})")
    return number


def _truncation(name, low, high, standardize):
    """Bounds and the standard-normal CDF interval they cut out."""
    low = None if low is None else _finite(low, f"{name}: low")
    high = None if high is None else _finite(high, f"{name}: high")
    if low is not None and high is not None and not low < high:
        raise ValueError(f"{name}: low must be below high (got low={low!r}, high={high!r})")
    lower = 0.0 if low is None else _STANDARD.cdf(standardize(low))
    upper = 1.0 if high is None else _STANDARD.cdf(standardize(high))
    if upper - lower < 1e-12:
        raise ValueError(
            f"{name}: the bounds low={low!r}, high={high!r} leave (almost) no probability"
        )
    return low, high, (lower, upper)


def _truncated_standard_quantile(p, interval):
    lower, upper = interval
    return _STANDARD.inv_cdf(min(max(lower + p * (upper - lower), _P_LOW), _P_HIGH))


def _clipped(value, low, high):
    if low is not None:
        value = max(value, low)
    if high is not None:
        value = min(value, high)
    return value


# -- the ensemble --------------------------------------------------------------


@dataclass(frozen=True)
class Member:
    """One member of an ensemble: the base run with its parameter values.

    Attributes
    ----------
    index : int
        Position in the ensemble, from 0.
    parameters : dict
        The member's value of every varied parameter.
    config : RunConfig
        The base configuration with the model and release parameters applied.
    release_factor : float
        Factor on the release thickness (``release_thickness_factor``).
    release_volume : float or None
        Volume the release is scaled to, m^3 (``release_volume``).
    """

    index: int
    parameters: dict
    config: runner.RunConfig
    release_factor: float = 1.0
    release_volume: float | None = None


class Ensemble:
    """A base run and the values its members take.

    Parameters
    ----------
    base : RunConfig or str or os.PathLike
        The base run (a path is read with
        :func:`~landlab_granularflow.runner.load_config`; an ``[ensemble]``
        table in the file is left out).
    parameters : mapping, optional
        Parameter name to :class:`Distribution` (or a configuration table of
        one, or a list: a :class:`Choice`), for a sampled ensemble of
        ``size`` members. Names: see the module docstring.
    size : int, optional
        Number of sampled members.
    members : sequence of mapping, optional
        Instead of ``parameters`` and ``size``: each member's values, every
        member giving the same parameters.
    seed : int, optional
        Seed of the sampling (>= 0).
    releases : mapping, optional
        Alternative releases for the ``release`` parameter: name to a table
        like :attr:`RunConfig.release <landlab_granularflow.runner.RunConfig>`
        (paths resolved). ``"base"`` is the base run's release.

    Raises
    ------
    ValueError
        For an unknown parameter, a distribution that does not fit it, an
        unknown release or law name, or a release parameter that does not
        fit the release.

    Examples
    --------
    >>> from landlab_granularflow.demo import DEMO_CONFIG
    >>> ensemble = Ensemble(
    ...     DEMO_CONFIG,
    ...     {"basal_friction_angle": Normal(22.0, 1.5, low=19.0, high=25.0),
    ...      "release_thickness_factor": Uniform(0.8, 1.2)},
    ...     size=8, seed=42,
    ... )
    >>> len(ensemble), ensemble.parameter_names
    (8, ('basal_friction_angle', 'release_thickness_factor'))
    >>> member = ensemble.members[3]
    >>> member.config.model["basal_friction_angle"] == member.parameters["basal_friction_angle"]
    True
    >>> Ensemble(DEMO_CONFIG, {"friction": Uniform(20.0, 24.0)}, size=4)
    Traceback (most recent call last):
    ...
    ValueError: unknown ensemble parameter 'friction'; the parameters are [...]

    An explicit list of members:

    >>> listed = Ensemble(DEMO_CONFIG, members=[{"rheology": "hydraulic"},
    ...                                         {"rheology": "savage_hutter"}])
    >>> [m.config.model["rheology"] for m in listed.members]
    ['hydraulic', 'savage_hutter']
    """

    def __init__(self, base, parameters=None, *, size=None, members=None, seed=0, releases=None):
        if not isinstance(base, runner.RunConfig):
            base = runner.load_config(Path(base))
        self._base = base
        self._releases = {BASE_RELEASE: dict(base.release)}
        for name, release in dict(releases or {}).items():
            if name == BASE_RELEASE:
                raise ValueError(f"releases: the name {BASE_RELEASE!r} is the base release")
            self._releases[str(name)] = dict(release)
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer (got {seed!r})")
        self._seed = int(seed)
        if members is not None:
            if parameters is not None or size is not None:
                raise ValueError(
                    "give either parameters and size (a sampled ensemble) or members "
                    "(an explicit list), not both"
                )
            self._distributions = None
            values = self._listed(members)
        else:
            if not parameters:
                raise ValueError("parameters must give at least one parameter's distribution")
            if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 1:
                raise ValueError(f"size must be a positive number of members (got {size!r})")
            self._distributions = {
                str(name): distribution_from_table(spec, str(name))
                for name, spec in dict(parameters).items()
            }
            for name, distribution in self._distributions.items():
                self._check_distribution(name, distribution)
            values = [
                {
                    name: _as_value(name, d.quantile(_uniform(self._seed, index, name)))
                    for name, d in self._distributions.items()
                }
                for index in range(int(size))
            ]
        self._check_release_parameters(values)
        self._members = tuple(self._member(index, v) for index, v in enumerate(values))

    @property
    def base(self):
        """The base run configuration."""
        return self._base

    @property
    def seed(self):
        """Seed of the sampling (None for an explicit list of members)."""
        return None if self._distributions is None else self._seed

    @property
    def distributions(self):
        """Parameter name to distribution (None for an explicit list of members)."""
        return None if self._distributions is None else dict(self._distributions)

    @property
    def releases(self):
        """Release name to release table, ``"base"`` first."""
        return copy.deepcopy(self._releases)

    @property
    def members(self):
        """The members, a tuple of :class:`Member`."""
        return self._members

    @property
    def parameter_names(self):
        """Names of the varied parameters, in the order given."""
        return tuple(self._members[0].parameters) if self._members else ()

    def __len__(self):
        return len(self._members)

    def __repr__(self):
        how = "listed" if self.seed is None else f"seed={self.seed}"
        return (
            f"<Ensemble of {len(self)} members ({how}) varying {', '.join(self.parameter_names)}>"
        )

    # -- checks --------------------------------------------------------------

    def _check_distribution(self, name, distribution):
        _known_parameter(name)
        if name in CHOICE_PARAMETERS:
            if not isinstance(distribution, Choice):
                raise ValueError(
                    f"{name} is chosen from a list: give it a choice distribution "
                    f"(got {distribution!r})"
                )
            for value in distribution.values:
                self._check_choice(name, value)
        elif isinstance(distribution, Choice):
            for value in distribution.values:
                _number(name, value)

    def _check_choice(self, name, value):
        if name == "release":
            if value not in self._releases:
                raise ValueError(
                    f"release: unknown release {value!r}; the releases are {list(self._releases)}"
                )
            return
        law = _LAWS[name]
        if isinstance(value, str):
            if value not in law.registry:
                raise ValueError(
                    f"{name}: unknown law {value!r}; choose one of {sorted(law.registry)}"
                )
        elif isinstance(value, dict):
            runner.build_component_keywords({name: value}, where=f"{name} {_label(value)}")
        else:
            raise ValueError(f"{name} must be a law's name or a table with a name (got {value!r})")

    def _listed(self, members):
        if isinstance(members, dict) or not len(members):
            raise ValueError(f"members must be a non-empty list of tables (got {members!r})")
        members = [dict(m) if isinstance(m, dict) else m for m in members]
        first = members[0]
        for index, member in enumerate(members):
            if not isinstance(member, dict) or not member:
                raise ValueError(
                    f"member {index} must be a table of parameter values (got {member!r})"
                )
            if set(member) != set(first):
                raise ValueError(
                    f"every member must give the same parameters: member {index} gives "
                    f"{sorted(member)}, member 0 {sorted(first)}"
                )
            for name, value in member.items():
                _known_parameter(name)
                if name in CHOICE_PARAMETERS:
                    self._check_choice(name, value)
                else:
                    member[name] = _number(name, value)
        return [{name: m[name] for name in first} for m in members]

    def _check_release_parameters(self, values):
        names = set(values[0]) if values else set()
        sizes = sorted(names & set(_RELEASE_SIZE))
        if len(sizes) > 1:
            raise ValueError(f"vary at most one of {list(_RELEASE_SIZE)} (got {sizes})")
        if "release_thickness" in names:
            used = {v.get("release", BASE_RELEASE) for v in values}
            rasters = sorted(n for n in used if "raster" in self._releases[n])
            if rasters:
                raise ValueError(
                    f"release_thickness sets the thickness of a polygon or mask release; "
                    f"the release(s) {rasters} are rasters: vary release_thickness_factor instead"
                )

    # -- members -------------------------------------------------------------

    def _member(self, index, values):
        base = self._base
        model = copy.deepcopy(base.model)
        release = copy.deepcopy(self._releases[values.get("release", BASE_RELEASE)])
        for law in _LAWS:
            if law in values:
                model[law] = copy.deepcopy(values[law])
        for name in _MODEL_NUMBERS:
            if name in values:
                _set_model_number(model, name, values[name])
        if "release_thickness" in values:
            release["thickness"] = values["release_thickness"]
        config = runner.RunConfig(
            dem=dict(base.dem),
            release=release,
            model=model,
            duration=base.duration,
            output_interval=base.output_interval,
            stop_at_rest=base.stop_at_rest,
            netcdf=base.netcdf,
            maps=False,
        )
        return Member(
            index=index,
            parameters=copy.deepcopy(values),
            config=config,
            release_factor=values.get("release_thickness_factor", 1.0),
            release_volume=values.get("release_volume"),
        )


def _known_parameter(name):
    if name not in NUMERIC_PARAMETERS and name not in CHOICE_PARAMETERS:
        raise ValueError(
            f"unknown ensemble parameter {name!r}; the parameters are "
            f"{sorted(NUMERIC_PARAMETERS) + sorted(CHOICE_PARAMETERS)}"
        )


def _number(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a number (got {value!r})")
    return float(value)


def _as_value(name, value):
    return value if name in CHOICE_PARAMETERS else float(value)


def _set_model_number(model, name, value):
    """Set a model number, in the law tables that take it too (they ignore [model])."""
    model[name] = value
    for law, base in _LAWS.items():
        table = model.get(law)
        if isinstance(table, dict) and table.get("name") in base.registry:
            if name in inspect.signature(base.registry[table["name"]]).parameters:
                table[name] = value


def _label(value):
    """A choice as text: a name, or a table as ``name(key=value, ...)``."""
    if isinstance(value, dict):
        rest = ", ".join(f"{k}={v!r}" for k, v in value.items() if k != "name")
        return f"{value.get('name')}({rest})"
    return str(value)


# -- running a member ----------------------------------------------------------


def run_member(member, *, maps=MEMBER_MAPS, numba_threads=1):
    """Run one member; return its maps and summary, or what went wrong.

    The run steps like :func:`landlab_granularflow.runner.run` (chunks that
    end on the output times, stopping at rest if the configuration says so)
    but records nothing, so a worker holds only the grid of the run.

    Parameters
    ----------
    member : Member
        The member.
    maps : sequence of str, optional
        Maps to return (from :data:`MEMBER_MAPS`).
    numba_threads : int or None, optional
        Threads of the numba kernels during the run (restored after); None
        leaves them as they are.

    Returns
    -------
    dict
        ``index``, and either ``maps`` (name to a ``(rows, columns)`` array,
        row 0 south) and ``summary`` (the scalars of
        :func:`~landlab_granularflow.runner.summarize` with ``at_rest``,
        ``came_to_rest`` and ``wall_time``), or ``error`` (``"ExceptionType: message"``) if the
        run raised.

    Examples
    --------
    >>> from landlab_granularflow.demo import DEMO_CONFIG
    >>> config = runner.load_config(DEMO_CONFIG, duration=1.0)
    >>> bad = Ensemble(config, members=[{"basal_friction_angle": 95.0}]).members[0]
    >>> run_member(bad)["error"]
    'ValueError: basal_friction_angle must be an angle in degrees in [0, 90) (got 95.0)'
    """
    start = time.perf_counter()
    previous = None
    try:
        if numba_threads is not None:
            import numba

            previous = numba.get_num_threads()
            numba.set_num_threads(int(numba_threads))
        grid, flow, released = runner.build_run(member.config)
        released = _scale_release(grid, released, member)
        _advance(flow, member.config)
        summary = runner.summarize(grid, flow, released)
        summary["at_rest"] = flow.at_rest
        summary["came_to_rest"] = math.nan if flow.came_to_rest is None else flow.came_to_rest
        fields = {**HAZARD_VARIABLES, "final_depth": "granular_flow__depth"}
        result_maps = {
            name: np.array(grid.at_node[fields[name]], dtype=float).reshape(grid.shape)
            for name in maps
        }
    except Exception as error:  # a failed member is reported, not raised
        return {"index": member.index, "error": f"{type(error).__name__}: {error}"}
    finally:
        if previous is not None:
            numba.set_num_threads(previous)
    summary["wall_time"] = time.perf_counter() - start
    return {"index": member.index, "maps": result_maps, "summary": _plain_summary(summary)}


def _scale_release(grid, released, member):
    factor = member.release_factor
    if member.release_volume is not None:
        volume = float(member.release_volume)
        if not volume > 0.0:
            raise ValueError(f"release_volume must be positive, m3 (got {volume!r})")
        if not released > 0.0:
            raise ValueError("the release holds no material: it cannot be scaled to a volume")
        factor = volume / released
    if not (math.isfinite(factor) and factor > 0.0):
        raise ValueError(f"release_thickness_factor must be positive (got {factor!r})")
    if factor != 1.0:
        grid.at_node["granular_flow__depth"] *= factor
        released *= factor
    return released


def _advance(flow, config):
    """Step the flow through the run as :func:`runner.run` does, recording nothing."""
    k = 0
    while flow.elapsed_time < config.duration:
        k += 1
        target = min(k * config.output_interval, config.duration)
        flow.run_one_step(target - flow.elapsed_time)
        if flow.elapsed_time < target:  # round-off: a second, tiny step lands on it
            flow.run_one_step(target - flow.elapsed_time)
        if config.stop_at_rest and flow.at_rest:
            break


def _plain_summary(summary):
    plain = {name: float(summary[name]) for name in SUMMARY_VARIABLES if name in summary}
    plain["peak_speed"] = float(summary["max_speed"])
    plain["steps"] = int(summary["steps"])
    plain["at_rest"] = bool(summary["at_rest"])
    return plain


# -- running an ensemble -------------------------------------------------------


def run_ensemble(ensemble, *, client=None, n_workers=2, progress=None, maps=MEMBER_MAPS):
    """Run the members on Dask and combine them into one dataset.

    Parameters
    ----------
    ensemble : Ensemble
        The ensemble.
    client : distributed.Client, optional
        Where to run. Default: the :func:`local_cluster` of ``n_workers``
        worker processes of one thread each (numba kernels on one thread
        too), started and closed here.
    n_workers : int, optional
        Workers of that cluster.
    progress : callable, optional
        Called as ``progress(completed, total, failed)`` as members finish.
    maps : sequence of str, optional
        Maps to keep of each member (default all of :data:`MEMBER_MAPS`).

    Returns
    -------
    xarray.Dataset
        See the module docstring. Members that raised are in ``failed`` and
        ``error``; the others are complete.

    Raises
    ------
    ImportError
        Without Dask (the ``dask`` extra).
    ValueError
        For a base run that cannot be built (checked before any member
        runs), or bad ``n_workers`` or ``maps``.
    """
    distributed = _import_distributed()
    maps = _checked_maps(maps)
    base = _base_dataset(ensemble.base)
    if client is not None:
        results = _run_on(distributed, client, ensemble.members, maps, progress)
    else:
        with local_cluster(n_workers) as cluster, distributed.Client(cluster) as own:
            results = _run_on(distributed, own, ensemble.members, maps, progress)
    return _combine(ensemble, base, results, maps)


def local_cluster(n_workers=2):
    """The :class:`distributed.LocalCluster` that :func:`run_ensemble` starts.

    ``n_workers`` worker processes of one thread each, with
    :data:`WORKER_ENV`, no dashboard and only errors logged. Use it as a
    context manager; connect a :class:`distributed.Client` to it to run
    several ensembles on one cluster.

    Raises
    ------
    ImportError
        Without Dask (the ``dask`` extra).
    ValueError
        If ``n_workers`` is not a positive integer.
    """
    distributed = _import_distributed()
    if isinstance(n_workers, bool) or not isinstance(n_workers, int) or n_workers < 1:
        raise ValueError(f"n_workers must be a positive integer (got {n_workers!r})")
    return distributed.LocalCluster(
        n_workers=n_workers,
        threads_per_worker=1,
        processes=True,
        env=WORKER_ENV,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    )


def run_serial(ensemble, *, progress=None, maps=MEMBER_MAPS, numba_threads=None):
    """Run the members one after the other in this process (no Dask needed).

    Parameters and the result are those of :func:`run_ensemble`;
    ``numba_threads`` is passed to :func:`run_member` (None: as they are).
    The maps are bitwise those of :func:`run_ensemble`.

    Examples
    --------
    >>> from landlab_granularflow.demo import DEMO_CONFIG
    >>> config = runner.load_config(DEMO_CONFIG, duration=2.0)
    >>> ensemble = Ensemble(config, members=[{"basal_friction_angle": 20.0},
    ...                                      {"basal_friction_angle": 95.0}])
    >>> ds = run_serial(ensemble)
    >>> ds["max_depth"].dims, ds["failed"].values.tolist()
    (('member', 'y', 'x'), [False, True])
    >>> ds["basal_friction_angle"].attrs["units"], str(ds["error"].values[1])[:11]
    ('degree', 'ValueError:')
    """
    maps = _checked_maps(maps)
    base = _base_dataset(ensemble.base)
    results = {}
    failed = 0
    for member in ensemble.members:
        results[member.index] = run_member(member, maps=maps, numba_threads=numba_threads)
        failed += "error" in results[member.index]
        if progress is not None:
            progress(len(results), len(ensemble), failed)
    return _combine(ensemble, base, results, maps)


def _import_distributed():
    try:
        import distributed
    except ImportError as error:
        raise ImportError(_DASK_MISSING) from error
    return distributed


def _checked_maps(maps):
    maps = tuple(maps)
    unknown = [name for name in maps if name not in MEMBER_MAPS]
    if unknown or not maps or len(set(maps)) != len(maps):
        raise ValueError(f"maps must name distinct maps of {list(MEMBER_MAPS)} (got {list(maps)})")
    return maps


def _run_on(distributed, client, members, maps, progress):
    token = uuid.uuid4().hex[:8]
    futures = client.map(
        run_member,
        members,
        key=[f"granularflow-member-{member.index}-{token}" for member in members],
        pure=False,
        maps=maps,
    )
    index_of = {future.key: member.index for future, member in zip(futures, members, strict=True)}
    results = {}
    failed = 0
    try:
        for future in distributed.as_completed(futures):
            index = index_of[future.key]
            if future.status == "finished":
                results[index] = future.result()
            else:  # the task itself catches errors: this is a lost worker or the like
                error = future.exception()
                results[index] = {"index": index, "error": f"{type(error).__name__}: {error}"}
            future.release()
            failed += "error" in results[index]
            if progress is not None:
                progress(len(results), len(members), failed)
    except BaseException:
        client.cancel(futures)
        raise
    return results


# -- the dataset -----------------------------------------------------------------


def _base_dataset(config):
    """The base run's dataset at the start: coordinates, terrain and attributes."""
    _, flow, _ = runner.build_run(config)
    return Recorder(flow).to_dataset()


def _combine(ensemble, base, results, maps):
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
            array = np.array([_label(v) for v in values], dtype=str)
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
        stop_at_rest=str(config.stop_at_rest),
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


# -- statistics ----------------------------------------------------------------


def succeeded(ds):
    """Boolean array over ``member``: the members that did not fail."""
    if "failed" not in ds:
        return np.ones(ds.sizes["member"], dtype=bool)
    return ~ds["failed"].values.astype(bool)


def exceedance_probability(ds, variable, threshold):
    """Probability that a map exceeds a threshold, over the members that succeeded.

    Parameters
    ----------
    ds : xarray.Dataset
        An ensemble dataset.
    variable : str
        A map with dimensions ``(member, y, x)``: ``"max_depth"`` (m),
        ``"max_pressure"`` (Pa), ``"max_speed"`` (m/s) ...
    threshold : float or sequence of float
        ``h*``, ``p*`` ...: in the variable's units.

    Returns
    -------
    xarray.DataArray
        ``(y, x)`` for one threshold, ``(threshold, y, x)`` for several: at
        each node the fraction of the succeeded members whose value is
        strictly greater than the threshold (NaN, such as a failed member's
        map or a never-reached arrival time, is not greater). All NaN if no
        member succeeded.

    Examples
    --------
    >>> ds = xr.Dataset({"max_depth": (("member", "y", "x"),
    ...                                [[[0.0, 1.0, 2.0]], [[0.0, 0.2, 3.0]]])})
    >>> exceedance_probability(ds, "max_depth", 0.5).values.tolist()
    [[0.0, 0.5, 1.0]]
    """
    values = _member_maps(ds, variable)
    thresholds = np.asarray(threshold, dtype=float)
    if thresholds.ndim > 1 or not np.all(np.isfinite(thresholds)):
        raise ValueError(f"threshold must be a finite number or a list of them (got {threshold!r})")
    ok = succeeded(ds)
    levels = xr.DataArray(np.atleast_1d(thresholds), dims="threshold")
    count = int(ok.sum())
    exceeded = (values.isel(member=ok) > levels).sum("member")
    probability = exceeded / count if count else xr.full_like(exceeded, np.nan, dtype=float)
    probability = probability.astype(float).transpose("threshold", "y", "x")
    units = values.attrs.get("units", "1")
    probability = probability.assign_coords(
        threshold=(
            "threshold",
            levels.values,
            {"units": units, "long_name": f"{variable} threshold"},
        )
    )
    probability.attrs = {
        "units": "1",
        "long_name": f"Probability that {variable} exceeds the threshold",
        "members_used": count,
        "comment": "fraction of the members that succeeded whose value is strictly greater",
    }
    return probability.isel(threshold=0) if thresholds.ndim == 0 else probability


def arrival_time_quantiles(ds, quantiles=(0.1, 0.5, 0.9)):
    """Quantiles of the arrival time at each node, over the members that succeeded.

    A member that never arrives at a node counts as arriving at +infinity.
    The ``q`` quantile is the earliest time by which at least a fraction
    ``q`` of the members have arrived (NumPy's ``inverted_cdf``), NaN where
    fewer than that fraction ever arrive.

    Parameters
    ----------
    ds : xarray.Dataset
        An ensemble dataset with ``arrival_time`` (s).
    quantiles : float or sequence of float, optional
        In [0, 1].

    Returns
    -------
    xarray.DataArray
        ``(y, x)`` for one quantile, ``(quantile, y, x)`` for several, s.

    Examples
    --------
    >>> nan = float("nan")
    >>> ds = xr.Dataset({"arrival_time": (("member", "y", "x"),
    ...                  [[[1.0, 5.0, nan]], [[2.0, nan, nan]], [[3.0, nan, 4.0]],
    ...                   [[4.0, nan, nan]]])})
    >>> arrival_time_quantiles(ds, [0.25, 0.5]).values.tolist()
    [[[1.0, 5.0, 4.0]], [[2.0, nan, nan]]]
    """
    values = _member_maps(ds, "arrival_time")
    levels = _checked_quantiles(quantiles)
    ok = succeeded(ds)
    data = values.values[ok]
    if data.shape[0]:
        data = np.where(np.isnan(data), np.inf, data)
        result = np.quantile(data, np.atleast_1d(levels), axis=0, method="inverted_cdf")
        result[np.isinf(result)] = np.nan
    else:
        result = np.full((np.atleast_1d(levels).size, *data.shape[1:]), np.nan)
    out = xr.DataArray(
        result,
        dims=("quantile", *values.dims[1:]),
        coords={
            "quantile": (
                "quantile",
                np.atleast_1d(levels),
                {"units": "1", "long_name": "Quantile"},
            ),
            **{name: values[name] for name in values.dims[1:] if name in values.coords},
        },
        attrs={
            "units": values.attrs.get("units", "s"),
            "long_name": "Quantile of the arrival time over the ensemble",
            "members_used": int(ok.sum()),
            "comment": "members that never arrive count as arriving at +infinity; NaN where "
            "fewer than that fraction of the members arrive",
        },
    )
    return out.isel(quantile=0) if np.ndim(levels) == 0 else out


class RunoutDistribution(NamedTuple):
    """The runout lengths of an ensemble: values and quantiles, m."""

    #: Runout length of every member that succeeded, ascending, along ``member``.
    values: xr.DataArray
    #: Quantiles, along ``runout_quantile``.
    quantiles: xr.DataArray


def runout_distribution(ds, quantiles=(0.05, 0.5, 0.95)):
    """The runout lengths of the members that succeeded and their quantiles.

    Quantiles interpolate linearly between the sorted values (NumPy's
    default method); they are NaN if no member succeeded.

    Examples
    --------
    >>> ds = xr.Dataset({"runout_length": ("member", [30.0, 10.0, 20.0, 99.0]),
    ...                  "failed": ("member", [False, False, False, True])})
    >>> runout = runout_distribution(ds, [0.0, 0.5, 0.75])
    >>> runout.values.values.tolist(), runout.quantiles.values.tolist()
    ([10.0, 20.0, 30.0], [10.0, 20.0, 25.0])
    """
    levels = np.atleast_1d(_checked_quantiles(quantiles))
    values = ds["runout_length"].isel(member=succeeded(ds))
    values = values.isel(member=np.argsort(values.values, kind="stable"))
    data = values.values
    result = np.quantile(data, levels) if data.size else np.full(levels.size, np.nan)
    attrs = {**ds["runout_length"].attrs, "members_used": int(data.size)}
    quantile_coord = ("runout_quantile", levels, {"units": "1", "long_name": "Quantile"})
    return RunoutDistribution(
        values=values,
        quantiles=xr.DataArray(
            result,
            dims="runout_quantile",
            coords={"runout_quantile": quantile_coord},
            attrs={**attrs, "long_name": "Quantile of the runout length over the ensemble"},
        ),
    )


def add_statistics(
    ds,
    *,
    depth_thresholds=(0.1, 0.5, 1.0),
    pressure_thresholds=(1e4, 1e5, 1e6),
    arrival_quantiles=(0.1, 0.5, 0.9),
    runout_quantiles=(0.05, 0.5, 0.95),
):
    """The dataset with its exceedance maps, arrival-time and runout quantiles added.

    Adds ``max_depth_exceedance`` ``(max_depth_threshold, y, x)``,
    ``max_pressure_exceedance`` ``(max_pressure_threshold, y, x)``,
    ``arrival_time_quantile`` ``(arrival_quantile, y, x)`` and
    ``runout_length_quantile`` ``(runout_quantile,)``: see
    :func:`exceedance_probability`, :func:`arrival_time_quantiles` and
    :func:`runout_distribution`. Thresholds are in m (``h*``) and Pa
    (``p*``). An empty list leaves a statistic out, as does a missing map.
    """
    ds = ds.copy()
    for variable, thresholds in (("max_depth", depth_thresholds),
                                 ("max_pressure", pressure_thresholds)):  # fmt: skip
        if variable in ds and len(thresholds):
            probability = exceedance_probability(ds, variable, list(thresholds))
            ds[f"{variable}_exceedance"] = probability.rename(threshold=f"{variable}_threshold")
    if "arrival_time" in ds and len(arrival_quantiles):
        quantile = arrival_time_quantiles(ds, list(arrival_quantiles))
        ds["arrival_time_quantile"] = quantile.rename(quantile="arrival_quantile")
    if len(runout_quantiles):
        ds["runout_length_quantile"] = runout_distribution(ds, list(runout_quantiles)).quantiles
    return ds


def _member_maps(ds, variable):
    if variable not in ds or ds[variable].dims != ("member", "y", "x"):
        maps = [n for n, v in ds.data_vars.items() if v.dims == ("member", "y", "x")]
        raise ValueError(f"variable must be a map of the members, one of {maps} (got {variable!r})")
    return ds[variable]


def _checked_quantiles(quantiles):
    levels = np.asarray(quantiles, dtype=float)
    if levels.ndim > 1 or levels.size == 0 or not np.all((levels >= 0.0) & (levels <= 1.0)):
        raise ValueError(f"quantiles must be numbers in [0, 1] (got {quantiles!r})")
    return levels


# -- figures -------------------------------------------------------------------


def plot_exceedance(ds, variable="max_depth", threshold=None, ax=None, *, cmap="YlOrRd"):
    """Draw ``P(variable > threshold)`` over the hillshade of the terrain.

    Parameters
    ----------
    ds : xarray.Dataset
        An ensemble dataset (with ``elevation``).
    variable : str, optional
        The map, ``"max_depth"`` or ``"max_pressure"`` say.
    threshold : float, optional
        In the variable's units. Default: the first of the dataset's
        ``<variable>_exceedance`` (see :func:`add_statistics`).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default a new figure).
    cmap : str, optional
        Colour map; nodes of probability 0 are transparent.

    Returns
    -------
    fig, ax
    """
    from .plot import plot_hazard_map

    stored = f"{variable}_exceedance"
    if threshold is None:
        if stored not in ds:
            raise ValueError(f"give a threshold: the dataset has no {stored} (add_statistics)")
        threshold = float(ds[f"{variable}_threshold"].values[0])
    probability = exceedance_probability(ds, variable, float(threshold))
    units = ds[variable].attrs.get("units", "")
    probability.attrs["long_name"] = "Exceedance probability"
    view = xr.Dataset(
        {"elevation": ds["elevation"], "probability": probability.drop_vars("threshold")}
    )
    fig, ax = plot_hazard_map(view, "probability", ax, threshold=0.0, cmap=cmap, vmin=0.0, vmax=1.0)
    members = int(probability.attrs["members_used"])
    level = f"{_plain(threshold)} {units}".strip()
    ax.set_title(f"P({variable} > {level}), {members} members")
    return fig, ax


def save_exceedance_maps(ds, folder):
    """Save a PNG of every exceedance map that :func:`add_statistics` stored.

    Files ``exceedance_max_depth_<h*>m.png`` and
    ``exceedance_max_pressure_<p*>Pa.png`` (``exceedance_max_depth_0.5m.png``,
    ``exceedance_max_pressure_100000Pa.png``) in ``folder`` (existing).

    Returns
    -------
    list of pathlib.Path
    """
    import matplotlib.pyplot as plt

    written = []
    for variable, units in (("max_depth", "m"), ("max_pressure", "Pa")):
        if f"{variable}_exceedance" not in ds:
            continue
        for threshold in ds[f"{variable}_threshold"].values:
            fig, _ = plot_exceedance(ds, variable, float(threshold))
            path = Path(folder) / f"exceedance_{variable}_{_plain(threshold)}{units}.png"
            fig.savefig(path, dpi=150, bbox_inches="tight")
            plt.close(fig)
            written.append(path)
    return written


def _plain(number):
    """A number for a file name: ``0.5``, ``1000000`` (no exponent)."""
    return np.format_float_positional(float(number), trim="-")


# -- configuration files --------------------------------------------------------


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
        The ``.toml`` file (see the module docstring).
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
        raise runner.ConfigError(f"{where}: {_unknown(table, _ENSEMBLE_ENTRIES)}")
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


def _unknown(entries, allowed):
    """``unknown entries [...]; allowed: [...]`` for the entries not in ``allowed``."""
    unknown = sorted(set(entries) - set(allowed))
    return (
        f"unknown entr{'y' if len(unknown) == 1 else 'ies'} {unknown}; allowed: {sorted(allowed)}"
    )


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


# -- command line --------------------------------------------------------------


class MemberProgress:
    """A one-line progress bar of the completed members, redrawn in place on a stream.

    Call it as ``progress(completed, total, failed)``; it ends the line at the
    last member.
    """

    def __init__(self, stream=None, width=30):
        self.stream = stream or sys.stderr
        self.width = width

    def __call__(self, completed, total, failed=0):
        bar = ("#" * round(self.width * completed / total)).ljust(self.width, ".")
        print(
            f"\r[{bar}] {completed}/{total} members ({failed} failed)",
            end="\n" if completed >= total else "",
            file=self.stream,
            flush=True,
        )


def add_ensemble_arguments(parser):
    """Add the arguments of ``granularflow ensemble`` to an argparse parser."""
    parser.add_argument("config", type=Path, help="run configuration with an [ensemble] table")
    parser.add_argument(
        "--output", type=Path, default=None, help="output folder (default: next to CONFIG)"
    )
    parser.add_argument("--members", type=int, help="number of sampled members (overrides)")
    parser.add_argument("--seed", type=int, help="seed of the sampling (overrides)")
    parser.add_argument(
        "--workers", type=int, help="LocalCluster workers, 0: in this process (overrides)"
    )
    parser.add_argument("--scheduler", help="address of a running Dask scheduler to use instead")
    parser.add_argument("--duration", type=float, help="simulated time, s (overrides)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


def ensemble_cli(args):
    """Run ``granularflow ensemble`` with parsed arguments; returns the exit status.

    0 when at least one member succeeded (failures are listed), 1 when all
    failed, :data:`landlab_granularflow.runner.BAD_INPUT` (2) for input that
    cannot run, with one line ``granularflow: error: ...``.
    """
    overrides = {} if args.duration is None else {"duration": args.duration}
    progress = None if args.quiet else MemberProgress()
    output = args.output or args.config.parent / f"{args.config.stem}-ensemble"
    start = time.perf_counter()
    try:
        settings = load_ensemble(
            args.config, size=args.members, seed=args.seed, workers=args.workers, **overrides
        )
        ensemble = settings.ensemble
        where = _where(args.scheduler, settings.workers)
        print(f"ensemble: {len(ensemble)} members of {args.config.name} {where}")
        if args.scheduler is not None:
            distributed = _import_distributed()
            with distributed.Client(args.scheduler) as client:
                ds = run_ensemble(ensemble, client=client, progress=progress)
        elif settings.workers == 0:
            ds = run_serial(ensemble, progress=progress, numba_threads=1)
        else:
            ds = run_ensemble(ensemble, n_workers=settings.workers, progress=progress)
        ds = add_statistics(ds, **settings.statistics)
        output.mkdir(parents=True, exist_ok=True)
        files = [Path(write_ensemble(ds, output / settings.netcdf))]
        if settings.maps and int(succeeded(ds).sum()):
            files += save_exceedance_maps(ds, output)
    except (ValueError, OSError, ImportError) as error:
        print(f"granularflow: error: {error}", file=sys.stderr)
        return runner.BAD_INPUT
    for line in format_ensemble_summary(ds, time.perf_counter() - start):
        print(line)
    for path in files:
        print(f"wrote {path}")
    return 0 if succeeded(ds).any() else 1


def _where(scheduler, workers):
    if scheduler is not None:
        return f"on the Dask scheduler {scheduler}"
    if workers == 0:
        return "in this process"
    return f"on {workers} worker{'s' if workers > 1 else ''}"


def format_ensemble_summary(ds, wall_time=None):
    """The summary of an ensemble dataset as lines of text.

    Examples
    --------
    >>> ds = xr.Dataset({"runout_length": ("member", [200.0, 220.0, np.nan]),
    ...                  "failed": ("member", [False, False, True]),
    ...                  "error": ("member", ["", "", "ValueError: bad"])},
    ...                 coords={"member": [0, 1, 2], "voellmy_xi": ("member", [1.0, 2.0, -3.0])})
    >>> print("\\n".join(format_ensemble_summary(ds)))
    3 members: 2 run, 1 failed
    runout length, m: min 200.0, 5% 201.0, 50% 210.0, 95% 219.0, max 220.0
    failed: member 2 (voellmy_xi=-3): ValueError: bad
    """
    ok = succeeded(ds)
    n = ds.sizes["member"]
    line = f"{n} members: {int(ok.sum())} run, {n - int(ok.sum())} failed"
    if wall_time is not None:
        line += f", {wall_time:.1f} s wall time ({n / wall_time * 60.0:.1f} members/min)"
    lines = [line]
    if ok.any():
        runout = runout_distribution(ds, (0.05, 0.5, 0.95))
        quantiles = ", ".join(
            f"{100 * q:g}% {v:.1f}"
            for q, v in zip(runout.quantiles["runout_quantile"].values, runout.quantiles.values,
                            strict=True)
        )  # fmt: skip
        lines.append(
            f"runout length, m: min {float(runout.values.min()):.1f}, {quantiles}, "
            f"max {float(runout.values.max()):.1f}"
        )
    names = [n for n, c in ds.coords.items() if c.dims == ("member",) and n != "member"]
    for index in np.flatnonzero(~ok):
        member = ds.isel(member=int(index))
        values = ", ".join(f"{n}={_short(member[n].values.item())}" for n in names)
        lines.append(f"failed: member {int(member['member'])} ({values}): {member['error'].item()}")
    return lines


def _short(value):
    return f"{value:.6g}" if isinstance(value, float) else str(value)


def main_ensemble(argv=None):
    """Entry point of ``python -m landlab_granularflow.ensemble``; returns the exit status."""
    parser = argparse.ArgumentParser(
        prog="granularflow ensemble",
        description="Run an ensemble of a runout configuration on Dask.",
    )
    return ensemble_cli(add_ensemble_arguments(parser).parse_args(argv))


if __name__ == "__main__":
    sys.exit(main_ensemble())
