"""The ``[model]`` table of a run configuration: the component's keywords, checked.

A TOML ``[model]`` table (see :mod:`landlab_granularflow.runner`) holds the
keywords of :class:`~landlab_granularflow.ShallowGranularFlow`, the
parameters of the laws it selects by name, and the numerical options
(:class:`~landlab_granularflow.options.NumericalOptions`) as flat entries.
:func:`build_component_keywords` checks the entries' names and types and
turns the table into the component's keywords; :class:`ConfigError` is the
error of a configuration that cannot be run.
"""

from . import rheology as _rheology
from .component import own_keywords
from .options import NumericalOptions


class ConfigError(ValueError):
    """A configuration file that cannot be run; the message names the entry."""


def is_number(value):
    """True for an int or a float, not a bool (TOML's true and false).

    Examples
    --------
    >>> is_number(2), is_number(2.5), is_number(True)
    (True, True, False)
    """
    return isinstance(value, int | float) and not isinstance(value, bool)


def build_component_keywords(model, *, where="the configuration"):
    """Turn a ``[model]`` table into keywords of :class:`ShallowGranularFlow`.

    ``rheology`` and ``basal_friction`` may be strings or tables with a
    ``name`` and the class's own parameters; tables become instances. The
    numerical options (:class:`~landlab_granularflow.options.NumericalOptions`)
    are entries of the table too and become the ``options`` dict. Every
    other entry must be a keyword of the component or a parameter that a law
    selected by name declares. Each must have the type of its default (a
    number for a number or None, true or false for a boolean, a string for a
    string); the component checks the values.

    Examples
    --------
    >>> keywords = build_component_keywords({"rheology": {"name": "hungr",
    ...     "loading_strain": 0.1}, "basal_friction_angle": 25.0, "cfl": 0.3})
    >>> type(keywords["rheology"]).__name__, keywords["basal_friction_angle"]
    ('Hungr', 25.0)
    >>> keywords["options"]
    {'cfl': 0.3}
    >>> build_component_keywords({"basal_fricton_angle": 20.0})
    Traceback (most recent call last):
    ...
    landlab_granularflow.model_table.ConfigError: the configuration: [model] basal_fricton_angle...
    >>> build_component_keywords({"density": "dense"})
    Traceback (most recent call last):
    ...
    landlab_granularflow.model_table.ConfigError: the configuration: [model] density must be ...
    """
    # The table is flat: ``options`` is made of its entries, not an entry itself.
    own = {name: p.default for name, p in own_keywords().items() if name != "options"}
    numerics = NumericalOptions.defaults()
    keywords, options = {}, {}
    for name, value in model.items():
        if name == "entrainment":
            # The law needs the erodible layer too: they go together in a table.
            raise ConfigError(
                f"{where}: [model] entrainment belongs in an [entrainment] table, with its "
                "parameters and the erodible layer (law = ..., soil_depth = ...)"
            )
        if isinstance(value, dict) and name in _rheology.LAWS:
            keywords[name] = _instance(value, _rheology.LAWS[name], name, where)
            continue
        if name in numerics:
            _check_model_type(name, value, numerics[name], where)
            options[name] = value
            continue
        if name in own:
            _check_model_type(name, value, own[name], where)
        keywords[name] = value
    if options:
        keywords["options"] = options
    laws = {name: keywords.get(name, own[name]) for name in _rheology.LAWS}
    law_parameters = [name for name in model if name not in own and name not in numerics]
    try:
        _rheology.check_law_keywords(
            laws["rheology"], laws["basal_friction"], law_parameters, known=[*own, *numerics]
        )
    except ValueError as error:
        raise ConfigError(f"{where}: [model] {error}") from None
    declared = _rheology.declarations()
    for name in law_parameters:
        _check_model_type(name, model[name], declared[name].default, where)
    return keywords


def _check_model_type(name, value, default, where):
    """Raise a ConfigError unless ``value`` has the type of the keyword's ``default``."""
    if isinstance(default, bool):
        valid, description = isinstance(value, bool), "true or false"
    elif isinstance(default, str):
        valid = isinstance(value, str)
        description = "a name or a table with a name" if name in _rheology.LAWS else "a string"
    else:  # a number, or None for an optional number
        valid, description = is_number(value), "a number"
    if not valid:
        raise ConfigError(f"{where}: [model] {name} must be {description} (got {value!r})")


def _instance(table, base, name, where):
    parameters = dict(table)
    law = parameters.pop("name", None)
    if law not in base.registry:
        raise ConfigError(
            f"{where}: [model] {name} needs a name, one of {sorted(base.registry)} (got {law!r})"
        )
    try:
        return base.registry[law](**parameters)
    except (TypeError, ValueError) as error:
        raise ConfigError(f"{where}: [model] {name} {law!r}: {error}") from None
