"""Parameters that a law declares once: name, units, default, check and description.

A law (a lateral stress closure or a basal friction law) lists its
parameters in the class attribute ``declared_parameters``, a tuple of
:class:`Parameter`. Everything else about them follows from that tuple:

* the constructor (:class:`DeclaredParameters`): keyword-only arguments
  with the declared defaults, each checked by its validator, an unknown
  keyword refused by name;
* :meth:`~DeclaredParameters.parameters`, the values for metadata, and
  :meth:`~DeclaredParameters.parameter_units`, their units in the NetCDF
  files;
* the keywords that reach the law from the component and from a TOML
  ``[model]`` table, and the parameters an ensemble can vary (see
  :func:`landlab_granularflow.rheology.keywords_of`).

A law's cross-parameter checks (``delta <= phi``, ``zeta1 < zeta2``) stay in
its own constructor, after the generic checks.

A validator is a function ``validate(value, name)`` that returns the value
as the law keeps it, or raises a ValueError that names the parameter, the
value and the bound. Numbers that may be maps (one value per node) are kept
as float arrays: angles as
:func:`~landlab_granularflow.validate.angle_in_degrees` returns them (0-d for
one angle), other numbers as 1-d arrays (:func:`positive_values`). The laws'
arithmetic depends on that shape to the last bit: numpy functions of a 0-d
array return numpy scalars, whose powers numpy computes by another routine
than those of arrays (``np.cos(a) ** 2`` differs in the last bit for about
one angle in a thousand), so a validator keeps the shape the law was written
for.
"""

import difflib
import inspect
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..validate import angle_in_degrees
from ..validate import positive


@dataclass(frozen=True)
class Parameter:
    """The declaration of one parameter of a law.

    Attributes
    ----------
    name : str
        Keyword of the constructor (and of the component, for a law selected
        by name).
    units : str or None
        UDUNITS string of a quantity (``"degree"``, ``"m"``, ``"m s-2"``,
        ``"1"`` for a pure number); None for a setting that is not one (a
        name, a number of iterations).
    default : object
        Value when the keyword is not given.
    validate : callable
        ``validate(value, name)``: the checked value, or a ValueError.
    doc : str
        What the parameter is, in a few words (the ``long_name`` in files).

    Examples
    --------
    >>> length = Parameter("length", "m", 1.0, positive_values, "Length of a thing")
    >>> length.check(2)
    array([2.])
    >>> length.check(-2)
    Traceback (most recent call last):
    ...
    ValueError: length must be a positive number or one per node (got -2)
    """

    name: str
    units: str | None
    default: Any
    validate: Callable[[Any, str], Any]
    doc: str

    @property
    def is_quantity(self):
        """True if the parameter is a physical quantity (it has units)."""
        return self.units is not None

    def check(self, value):
        """``value`` as the law keeps it, checked by the validator."""
        return self.validate(value, self.name)


class DeclaredParameters:
    """Mixin: a constructor, ``parameters()`` and units from ``declared_parameters``.

    A subclass lists its parameters in ``declared_parameters``; the
    constructor takes each as a keyword (the declared default if it is not
    given), checks it, and keeps the checked values in ``self._values`` for
    the subclass's own ``__init__`` to derive what its kernels need from.

    Examples
    --------
    >>> class Spring(DeclaredParameters):
    ...     declared_parameters = (
    ...         Parameter("stiffness", "N m-1", 10.0, positive, "Spring stiffness"),
    ...     )
    >>> Spring(stiffness=20).parameters(), Spring.parameter_units()
    ({'stiffness': 20.0}, {'stiffness': 'N m-1'})
    >>> import inspect
    >>> inspect.signature(Spring)
    <Signature (*, stiffness=10.0)>
    >>> Spring(stifness=20)
    Traceback (most recent call last):
    ...
    ValueError: stifness: not a parameter of Spring (did you mean stiffness?); ...
    """

    declared_parameters = ()

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if "__init__" in cls.__dict__ and "declared_parameters" not in cls.__dict__:
            # A constructor of its own and no declaration: inspect reads that
            # constructor, not the signature of a declaring parent.
            cls.__signature__ = None
        else:
            # help() and inspect show the declared keywords, not ``**values``.
            cls.__signature__ = inspect.Signature(
                [
                    inspect.Parameter(p.name, inspect.Parameter.KEYWORD_ONLY, default=p.default)
                    for p in cls.declared_parameters
                ]
            )

    def __init__(self, **values):
        refuse_unknown(
            values, self.parameter_names(), f"a parameter of {type(self).__name__}",
            "its parameters are",
        )  # fmt: skip
        self._values = {
            p.name: p.check(values.get(p.name, p.default)) for p in self.declared_parameters
        }

    @classmethod
    def parameter_names(cls):
        """Names of the declared parameters, in the order declared."""
        return tuple(p.name for p in cls.declared_parameters)

    @classmethod
    def parameter_units(cls):
        """Units of the declared parameters that are quantities, by name."""
        return {p.name: p.units for p in cls.declared_parameters if p.is_quantity}

    def parameters(self):
        """The law's parameters, for metadata: a float for one value, an array for a map.

        The values as given, defaults filled in: ``type(law)(**law.parameters())``
        is the same law.
        """
        return {p.name: scalar_or_map(self._values[p.name]) for p in self.declared_parameters}


def did_you_mean(names, candidates):
    """`` (did you mean ...?)`` with the candidates close to ``names``, or ``""``.

    Examples
    --------
    >>> did_you_mean(["basal_fricton_angle"], ["basal_friction_angle", "voellmy_xi"])
    ' (did you mean basal_friction_angle?)'
    >>> did_you_mean(["friction"], ["voellmy_xi"])
    ''
    """
    close = sorted(
        {match for name in names for match in difflib.get_close_matches(name, candidates, n=1)}
    )
    return f" (did you mean {' or '.join(close)}?)" if close else ""


def refuse_unknown(given, names, what, listing):
    """Raise a ValueError naming the entries of ``given`` that are not in ``names``.

    Examples
    --------
    >>> refuse_unknown({"stifness": 1}, ["stiffness"], "a parameter", "the parameters are")
    Traceback (most recent call last):
    ...
    ValueError: stifness: not a parameter (did you mean stiffness?); the parameters are [...
    """
    unknown = sorted(map(str, set(given) - set(names)))
    if unknown:
        raise ValueError(
            f"{', '.join(unknown)}: not {what}{did_you_mean(unknown, names)}; "
            f"{listing} {list(names)}"
        )


def qualified_name(prefix, name):
    """``prefix_name``, or ``name`` if it begins with ``prefix_`` (no repeated word).

    Examples
    --------
    >>> qualified_name("basal", "voellmy_xi"), qualified_name("basal", "basal_friction_angle")
    ('basal_voellmy_xi', 'basal_friction_angle')
    """
    return name if name.startswith(f"{prefix}_") else f"{prefix}_{name}"


def law_entries(earth_pressure, basal, read):
    """``read(law)`` of a closure and a basal law in one dict, each name prefixed with its law's.

    The prefixes are ``rheology_`` and ``basal_`` (:func:`qualified_name`).

    Examples
    --------
    >>> from landlab_granularflow.rheology import Coulomb, Hydraulic
    >>> law_entries(Hydraulic(), Coulomb(), lambda law: law.parameter_units())
    {'basal_friction_angle': 'degree'}
    """
    entries = {}
    for law, prefix in ((earth_pressure, "rheology"), (basal, "basal")):
        entries.update({qualified_name(prefix, k): v for k, v in read(law).items()})
    return entries


def scalar_or_map(values):
    """A float for an array of one value, the array (a copy) for more; others unchanged.

    Examples
    --------
    >>> scalar_or_map(np.array([2.0])), scalar_or_map(np.array([1.0, 2.0])), scalar_or_map(None)
    (2.0, array([1., 2.]), None)
    """
    if not isinstance(values, np.ndarray):
        return values
    return float(values.ravel()[0]) if values.size == 1 else values.copy()


def check_map_sizes(values, n_nodes, what):
    """Raise ValueError if a parameter map in ``values`` does not have one value per node.

    ``values`` are a law's checked parameters by name; ``what`` names the
    kind of map in the message.

    Examples
    --------
    >>> check_map_sizes({"xi": np.ones(3)}, 4, "basal friction map")
    Traceback (most recent call last):
    ...
    ValueError: basal friction map xi has 3 values for 4 nodes
    """
    for key, value in values.items():
        if isinstance(value, np.ndarray) and value.size not in (1, n_nodes):
            raise ValueError(f"{what} {key} has {value.size} values for {n_nodes} nodes")


# -- validators ---------------------------------------------------------------


def single_angle(value, name):
    """One angle in degrees in [0, 90), as a float.

    Examples
    --------
    >>> single_angle([30, 35], "phi")
    Traceback (most recent call last):
    ...
    ValueError: phi must be a single angle (got [30, 35])
    """
    angle = angle_in_degrees(value, name)
    if angle.ndim:
        raise ValueError(f"{name} must be a single angle (got {value!r})")
    return float(angle)


def positive_values(value, name):
    """Finite numbers > 0, one or one per node, as a 1-d float array.

    Examples
    --------
    >>> positive_values([1, 2], "xi")
    array([1., 2.])
    """
    return _values_per_node(value, name, lambda values: values > 0.0, "a positive number")


def non_negative_values(value, name):
    """Finite numbers >= 0, one or one per node, as a 1-d float array.

    Examples
    --------
    >>> non_negative_values(0, "growth_rate")
    array([0.])
    >>> non_negative_values(-0.01, "growth_rate")
    Traceback (most recent call last):
    ...
    ValueError: growth_rate must be a number >= 0 or one per node (got -0.01)
    """
    return _values_per_node(value, name, lambda values: values >= 0.0, "a number >= 0")


def _values_per_node(value, name, accepted, what):
    """``value`` as a 1-d float array of finite numbers that ``accepted`` holds for."""
    try:
        values = np.atleast_1d(np.asarray(value, dtype=float)).ravel()
    except (TypeError, ValueError):
        values = np.empty(0)
    if values.size == 0 or not np.all(np.isfinite(values) & accepted(values)):
        raise ValueError(f"{name} must be {what} or one per node (got {value!r})")
    return values


def fractions(value, name):
    """Numbers in (0, 1], one or one per node, as a 1-d float array.

    Examples
    --------
    >>> fractions(1.2, "phi_s")
    Traceback (most recent call last):
    ...
    ValueError: phi_s must be in (0, 1] (got 1.2)
    """
    values = positive_values(value, name)
    _check_at_most_one(values, value, name)
    return values


def single_fraction(value, name):
    """One number in (0, 1], as a float."""
    number = positive(value, name)
    _check_at_most_one(number, value, name)
    return number


def count(value, name):
    """A whole number >= 0 (not a bool), as an int.

    Examples
    --------
    >>> count(2, "iterations")
    2
    >>> count(1.5, "iterations")
    Traceback (most recent call last):
    ...
    ValueError: iterations must be a non-negative integer (got 1.5)
    """
    if isinstance(value, bool) or not (isinstance(value, int | np.integer) and value >= 0):
        raise ValueError(f"{name} must be a non-negative integer (got {value!r})")
    return int(value)


def one_of(*choices):
    """A validator that accepts one of ``choices``.

    Examples
    --------
    >>> one_of("divergence", "componentwise")("diagonal", "switch")
    Traceback (most recent call last):
    ...
    ValueError: switch must be one of ['componentwise', 'divergence'] (got 'diagonal')
    """

    def validate(value, name):
        if not isinstance(value, str) or value not in choices:
            raise ValueError(f"{name} must be one of {sorted(choices)} (got {value!r})")
        return value

    return validate


def optional(validate):
    """A validator that accepts None (an unset option) or what ``validate`` accepts.

    Examples
    --------
    >>> optional(positive)(None, "rest") is None, optional(positive)(2, "rest")
    (True, 2.0)
    """

    def validate_or_none(value, name):
        return None if value is None else validate(value, name)

    return validate_or_none


def _check_at_most_one(values, given, name):
    if np.any(np.asarray(values) > 1.0):
        raise ValueError(f"{name} must be in (0, 1] (got {given!r})")


# -- declarations shared by several laws ------------------------------------

#: The basal friction angle: Coulomb and Voellmy friction, and the basal
#: angle of the Savage-Hutter and Hungr closures (a node array is a map).
BASAL_FRICTION_ANGLE = Parameter(
    "basal_friction_angle", "degree", 20.0, angle_in_degrees, "Basal friction angle delta"
)
#: The internal friction angle of the Savage-Hutter and Hungr closures.
INTERNAL_FRICTION_ANGLE = Parameter(
    "internal_friction_angle", "degree", 30.0, single_angle, "Internal friction angle phi"
)
