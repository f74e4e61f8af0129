"""Rheologies: lateral stress closures and basal friction laws.

Strings select a class by its registered name; the component's keywords are
passed to the class's constructor where it accepts them, so scripts can say
``rheology="savage_hutter", internal_friction_angle=35.0``, and a keyword
that neither selected class accepts is an error (see :func:`keywords_of`).
Instances can be passed instead of strings.
"""

import inspect

from .basal import BasalFriction
from .basal import Coulomb
from .basal import MuIFriction
from .basal import PouliquenForterre
from .basal import Voellmy
from .earth_pressure import EarthPressure
from .earth_pressure import Hydraulic
from .earth_pressure import SavageHutter
from .earth_pressure import savage_hutter_coefficients
from .hungr import Hungr
from .mu_i import MuI
from .mu_i import mu_i_coefficient_range

__all__ = [
    "BasalFriction",
    "Coulomb",
    "EarthPressure",
    "Hungr",
    "Hydraulic",
    "MuI",
    "MuIFriction",
    "PouliquenForterre",
    "SavageHutter",
    "Voellmy",
    "build",
    "keywords_of",
    "mu_i_coefficient_range",
    "savage_hutter_coefficients",
]


def keywords_of(choice, base):
    """Names of the keywords that selecting ``choice`` by name can pass on.

    The parameters of the registered class's constructor; none for a ready
    ``base`` instance or an unknown name (which :func:`build` reports).

    Examples
    --------
    >>> sorted(keywords_of("voellmy", BasalFriction))
    ['basal_friction_angle', 'gravity', 'voellmy_xi']
    >>> keywords_of(Coulomb(), BasalFriction)
    set()
    """
    if not isinstance(choice, str) or choice not in base.registry:
        return set()
    return set(inspect.signature(base.registry[choice]).parameters)


def build(choice, base, what, **parameters):
    """Return ``choice`` if it is a ``base`` instance, else build it by name.

    Parameters
    ----------
    choice : str or base instance
        Registered name or ready object.
    base : type
        :class:`EarthPressure` or :class:`BasalFriction`.
    what : str
        Name of the keyword, for error messages.
    **parameters
        Keywords offered to the constructor; those it does not accept are
        left out.

    Examples
    --------
    >>> build("coulomb", BasalFriction, "basal_friction", basal_friction_angle=30.0,
    ...       internal_friction_angle=40.0).parameters()
    {'basal_friction_angle': 30.0}
    >>> build("cohesive", BasalFriction, "basal_friction")
    Traceback (most recent call last):
    ...
    ValueError: unknown basal_friction 'cohesive'; choose one of ['coulomb', ...] or pass ...
    """
    if isinstance(choice, base):
        return choice
    try:
        cls = base.registry[choice]
    except (KeyError, TypeError):
        raise ValueError(
            f"unknown {what} {choice!r}; choose one of {sorted(base.registry)} "
            f"or pass a {base.__name__} instance"
        ) from None
    accepted = keywords_of(choice, base)
    return cls(**{k: v for k, v in parameters.items() if k in accepted})
