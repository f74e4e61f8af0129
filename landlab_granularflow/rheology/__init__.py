"""Rheologies: lateral stress closures and basal friction laws.

Strings select a class by its registered name; the component's keywords are
passed to the class's constructor where it accepts them, so scripts can say
``rheology="savage_hutter", internal_friction_angle=35.0``. Instances can be
passed instead of strings.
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
    "mu_i_coefficient_range",
    "savage_hutter_coefficients",
]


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
    accepted = inspect.signature(cls).parameters
    return cls(**{k: v for k, v in parameters.items() if k in accepted})
