"""Rheologies: lateral stress closures and basal friction laws.

Strings select a class by its registered name. Each law declares its
parameters (:mod:`.parameters`); a keyword of the component that names a
parameter of a law selected by name reaches that law, so scripts can say
``rheology="savage_hutter", internal_friction_angle=35.0``, and a keyword
that neither selected law declares is an error that names it
(:func:`check_law_keywords`). Instances can be passed instead of strings;
they take no keywords from the component. Every law method reads the
solver's arrays from one :class:`LawInputs`.
"""

from ..solver.law_inputs import LawInputs
from .basal import BasalFriction
from .coulomb import Coulomb
from .coulomb import Voellmy
from .earth_pressure import EarthPressure
from .earth_pressure import Hydraulic
from .earth_pressure import SavageHutter
from .earth_pressure import savage_hutter_coefficients
from .entrainment import Entrainment
from .entrainment import McDougallHungr
from .entrainment import ShearStressEntrainment
from .hungr import Hungr
from .mu_i import MuI
from .mu_i import mu_i_coefficient_range
from .mu_i_friction import MuIFriction
from .parameters import Parameter
from .parameters import did_you_mean
from .pouliquen_forterre import PouliquenForterre

__all__ = [
    "LAWS",
    "BasalFriction",
    "Coulomb",
    "EarthPressure",
    "Entrainment",
    "Hungr",
    "Hydraulic",
    "LawInputs",
    "McDougallHungr",
    "MuI",
    "MuIFriction",
    "Parameter",
    "PouliquenForterre",
    "SavageHutter",
    "ShearStressEntrainment",
    "Voellmy",
    "build",
    "build_laws",
    "check_law_keywords",
    "declarations",
    "keywords_of",
    "law_class",
    "law_label",
    "mu_i_coefficient_range",
    "savage_hutter_coefficients",
]

#: The component's keywords that select a law, and the interface of each.
LAWS = {"rheology": EarthPressure, "basal_friction": BasalFriction}


def keywords_of(choice, base):
    """Names of the keywords that selecting ``choice`` by name can pass on.

    The declared parameters of the registered class; none for a ready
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
    return set(base.registry[choice].parameter_names())


def declarations():
    """Every parameter that a registered law declares, by name.

    Laws that declare the same name mean the same quantity (a test checks
    that their units agree); the first declaration found is returned.

    Examples
    --------
    >>> declared = declarations()
    >>> declared["voellmy_xi"].units, declared["internal_friction_angle"].default
    ('m s-2', 30.0)
    """
    found = {}
    for base in LAWS.values():
        for cls in base.registry.values():
            for parameter in cls.declared_parameters:
                found.setdefault(parameter.name, parameter)
    return found


def law_label(choice):
    """A law as the user chose it: its name, or the class of the instance given.

    Examples
    --------
    >>> law_label("coulomb"), law_label(Coulomb())
    ("'coulomb'", 'Coulomb(...)')
    """
    return repr(choice) if isinstance(choice, str) else f"{type(choice).__name__}(...)"


def check_law_keywords(rheology, basal_friction, keywords, known=()):
    """Raise ValueError naming the keywords that neither selected law declares.

    Parameters
    ----------
    rheology, basal_friction : str or law instance
        The laws as chosen (a law given as an instance takes no keywords).
    keywords : iterable of str
        The keywords meant for the laws.
    known : iterable of str, optional
        Other keywords of the caller, for the suggestions of a misspelt name.

    Examples
    --------
    >>> check_law_keywords("savage_hutter", "voellmy", ["voellmy_xi"])
    >>> check_law_keywords("hydraulic", "pouliquen_forterre", ["basal_friction_angle"])
    Traceback (most recent call last):
    ...
    ValueError: basal_friction_angle: not a parameter of rheology 'hydraulic' or ...
    >>> check_law_keywords("savage_hutter", "coulomb", ["basal_fricton_angle"])
    Traceback (most recent call last):
    ...
    ValueError: basal_fricton_angle: unknown keyword (did you mean basal_friction_angle?); ...
    """
    # An unknown law name is the mistake to report, not the keywords it would take.
    for what, choice in (("rheology", rheology), ("basal_friction", basal_friction)):
        if not isinstance(choice, LAWS[what]):
            law_class(choice, LAWS[what], what)
    taken = keywords_of(rheology, EarthPressure) | keywords_of(basal_friction, BasalFriction)
    unused = sorted(set(keywords) - taken)
    if not unused:
        return
    declared = declarations()
    unknown = [name for name in unused if name not in declared]
    if unknown:
        raise ValueError(
            f"{', '.join(unknown)}: unknown keyword{'s' if len(unknown) > 1 else ''}"
            f"{did_you_mean(unknown, [*known, *declared])}; neither the component nor "
            "any law takes it"
        )
    raise ValueError(
        f"{', '.join(unused)}: not a parameter of rheology {law_label(rheology)} or "
        f"basal_friction {law_label(basal_friction)}; leave it out, or choose laws that take it"
    )


def build_laws(rheology, basal_friction, keywords, *, shared=None, known=()):
    """The lateral stress closure and the basal law of a run, built from the component's keywords.

    Parameters
    ----------
    rheology, basal_friction : str or law instance
        Registered names or ready objects.
    keywords : dict
        Law parameters by name; each must be declared by a law selected by
        name (:func:`check_law_keywords`) and reaches every such law that
        declares it.
    shared : dict, optional
        Settings of the caller that a law may declare too (the component's
        ``gravity``); they reach the laws that declare them and are never
        refused.
    known : iterable of str, optional
        The caller's own keywords, for the suggestions of a misspelt name.

    Returns
    -------
    EarthPressure, BasalFriction

    Examples
    --------
    >>> closure, law = build_laws("savage_hutter", "voellmy", {"basal_friction_angle": 25.0},
    ...                           shared={"gravity": 9.8})
    >>> closure.parameters()["basal_friction_angle"], law.parameters()["gravity"]
    (25.0, 9.8)
    """
    check_law_keywords(rheology, basal_friction, keywords, known)
    offered = {**(shared or {}), **keywords}
    return (
        build(rheology, EarthPressure, "rheology", **offered),
        build(basal_friction, BasalFriction, "basal_friction", **offered),
    )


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
    cls = law_class(choice, base, what)
    accepted = cls.parameter_names()
    return cls(**{k: v for k, v in parameters.items() if k in accepted})


def law_class(name, base, what):
    """The ``base`` class registered as ``name``; a ValueError naming ``what`` if none is.

    Examples
    --------
    >>> law_class("voellmy", BasalFriction, "basal_friction").__name__
    'Voellmy'
    """
    try:
        return base.registry[name]
    except (KeyError, TypeError):
        raise ValueError(
            f"unknown {what} {name!r}; choose one of {sorted(base.registry)} "
            f"or pass a {base.__name__} instance"
        ) from None
