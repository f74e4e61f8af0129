"""Distributions of the uncertain parameters of an ensemble, sampled through their inverse CDFs."""

import bisect
import copy
import inspect
import math
import zlib
from statistics import NormalDist

import numpy as np

#: Open interval the inverse CDFs are evaluated on.
_P_LOW, _P_HIGH = 2.0**-60, 1.0 - 2.0**-53
_STANDARD = NormalDist()


class Distribution:
    """A distribution of one parameter, sampled through its inverse CDF.

    Subclasses define :meth:`quantile`; a value is ``quantile(u)`` for a
    uniform ``u`` in [0, 1) (see ``docs/ensembles.md``, *Sampling*).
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
        return [self.quantile(uniform(seed, index, name)) for index in range(size)]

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
        raise ValueError(f"{where}: {unknown(entries, accepted)} for a {kind} distribution")
    try:
        return cls(**entries)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{where}: {error}") from None


def uniform(seed, index, name):
    """The uniform number in [0, 1) of member ``index`` for parameter ``name``."""
    sequence = np.random.SeedSequence(seed, spawn_key=(index, zlib.crc32(name.encode())))
    return float(np.random.default_rng(sequence).random())


def unknown(entries, allowed):
    """``unknown entries [...]; allowed: [...]`` for the entries not in ``allowed``."""
    unknown = sorted(set(entries) - set(allowed))
    return (
        f"unknown entr{'y' if len(unknown) == 1 else 'ies'} {unknown}; allowed: {sorted(allowed)}"
    )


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
