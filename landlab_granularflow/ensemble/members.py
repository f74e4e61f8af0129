"""Members of an ensemble: a base run and the parameter values each member applies to it."""

import copy
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import rheology as _rheology
from .. import runner
from ..component import own_keywords
from ..model_table import build_component_keywords
from ..rheology.entrainment import Entrainment
from ..rheology.entrainment import build_entrainment
from .distributions import Choice
from .distributions import distribution_from_table
from .distributions import uniform

#: The laws' parameters that are quantities (a name, a number of iterations
#: is not), the component's own keywords aside (``gravity``): units and long
#: name, from the laws' declarations.
LAW_PARAMETERS = {
    name: (parameter.units, parameter.doc)
    for name, parameter in _rheology.declarations().items()
    if parameter.is_quantity and name not in own_keywords()
}
#: The entrainment laws' parameters, set in the base run's ``[entrainment]``
#: table: units and long name.
ENTRAINMENT_PARAMETERS = {
    parameter.name: (parameter.units, parameter.doc)
    for cls in Entrainment.registry.values()
    for parameter in cls.declared_parameters
}
#: Numeric parameters: units and long name.
NUMERIC_PARAMETERS = {
    **LAW_PARAMETERS,
    **ENTRAINMENT_PARAMETERS,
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
#: Name of the base release in the ``release`` parameter.
BASE_RELEASE = "base"

_RELEASE_SIZE = ("release_thickness_factor", "release_thickness", "release_volume")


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
        ``size`` members. Names: see ``docs/ensembles.md``.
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
    >>> from landlab_granularflow.ensemble.distributions import Normal, Uniform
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
                    name: _as_value(name, d.quantile(uniform(self._seed, index, name)))
                    for name, d in self._distributions.items()
                }
                for index in range(int(size))
            ]
        self._check_release_parameters(values)
        self._check_entrainment_parameters(values)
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
        law = _rheology.LAWS[name]
        if isinstance(value, str):
            if value not in law.registry:
                raise ValueError(
                    f"{name}: unknown law {value!r}; choose one of {sorted(law.registry)}"
                )
        elif isinstance(value, dict):
            build_component_keywords({name: value}, where=f"{name} {label(value)}")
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

    def _check_entrainment_parameters(self, values):
        varied = [name for name in (values[0] if values else ()) if name in ENTRAINMENT_PARAMETERS]
        if not varied:
            return
        table = dict(self._base.entrainment)
        if not table:
            raise ValueError(
                f"{', '.join(varied)}: a parameter of bed entrainment, but the base run has no "
                "[entrainment] table"
            )
        law, _ = table.pop("law"), table.pop("soil_depth")
        for member in values:
            build_entrainment(law, {**table, **{name: member[name] for name in varied}})

    # -- members -------------------------------------------------------------

    def _member(self, index, values):
        base = self._base
        model = copy.deepcopy(base.model)
        release = copy.deepcopy(self._releases[values.get("release", BASE_RELEASE)])
        for law in _rheology.LAWS:
            if law in values:
                model[law] = copy.deepcopy(values[law])
        for name in LAW_PARAMETERS:
            if name in values:
                _set_law_parameter(model, name, values[name])
        if "release_thickness" in values:
            release["thickness"] = values["release_thickness"]
        entrainment = copy.deepcopy(base.entrainment)
        entrainment.update({n: v for n, v in values.items() if n in ENTRAINMENT_PARAMETERS})
        config = runner.RunConfig(
            dem=dict(base.dem),
            release=release,
            model=model,
            duration=base.duration,
            output_interval=base.output_interval,
            stop=base.stop,
            netcdf=base.netcdf,
            maps=False,
            entrainment=entrainment,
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


def _set_law_parameter(model, name, value):
    """Set a law parameter where the member's laws read it.

    In the table of each law given as a table that declares it (such a law
    reads no ``[model]`` entry), and in ``[model]`` for the laws selected by
    name, unless only tables take it: a ``[model]`` entry that no law takes
    is an error.
    """
    in_table = False
    for law, base in _rheology.LAWS.items():
        choice = model.get(law, own_keywords()[law].default)
        if isinstance(choice, dict):
            if name in _rheology.keywords_of(choice.get("name"), base):
                choice[name] = value
                in_table = True
        elif name in _rheology.keywords_of(choice, base):
            model[name] = value
    if not in_table:
        model[name] = value


def label(value):
    """A choice as text: a name, or a table as ``name(key=value, ...)``."""
    if isinstance(value, dict):
        rest = ", ".join(f"{k}={v!r}" for k, v in value.items() if k != "name")
        return f"{value.get('name')}({rest})"
    return str(value)
