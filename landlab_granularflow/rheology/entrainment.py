"""Bed entrainment laws: how fast a flow erodes the erodible layer it runs over.

A law gives the rate at which the bed under moving material is lowered,
measured vertically (m/s), from the flow's vertical thickness ``H``, its
3-D speed ``|u|`` along the bed, the cosine ``c`` of the bed slope and, for
laws that need it, the basal shear stress ``tau_b``. The eroded material
joins the flow; how it does (at rest, converted by mass from the bed's
density to the flow's) is the component's part, see
:mod:`landlab_granularflow.bed_erosion`.

Rates per unit bed area become rates per unit horizontal area by ``1 / c``:
a layer of bed-normal thickness ``e`` eroded from a bed of slope cosine
``c`` lowers the surface vertically by ``e / c``.

A law is a small object with declared parameters (see
:mod:`~landlab_granularflow.rheology.parameters`), selected by its
registered name like the rheologies (``entrainment="hungr"``), and one
method, :meth:`Entrainment.erosion_rate`, on the arrays of the nodes that
move. Each numeric parameter is a scalar or an array of one value per node
(a map).
"""

import numpy as np

from ..validate import positive
from ._selectable import Selectable
from .parameters import DeclaredParameters
from .parameters import Parameter
from .parameters import check_map_sizes
from .parameters import non_negative_values
from .parameters import optional
from .parameters import positive_values
from .parameters import refuse_unknown

#: Density of the erodible bed; None stands for the flow's density.
BED_DENSITY = Parameter(
    "bed_density", "kg m-3", None, optional(positive), "Bulk density of the erodible bed"
)


class Entrainment(Selectable, DeclaredParameters):
    """Interface of a bed entrainment law.

    A subclass declared with ``name="..."`` can be selected by that string;
    its ``declared_parameters`` give its constructor and :meth:`parameters`
    (:class:`~landlab_granularflow.rheology.parameters.DeclaredParameters`).

    Attributes
    ----------
    needs_shear_stress : bool
        If True :meth:`erosion_rate` receives the basal shear stress, else
        None in its place.
    """

    registry = {}
    needs_shear_stress = False

    @property
    def bed_density(self):
        """Bulk density of the bed, kg/m^3, or None for the flow's density."""
        return self._values["bed_density"]

    def erosion_rate(self, thickness, speed, cosine, shear_stress, bed_density, nodes):
        """Vertical rate at which the bed at ``nodes`` is lowered, m/s (>= 0).

        Parameters
        ----------
        thickness : ndarray of float
            Vertical thickness ``H`` of the flow at the nodes, m.
        speed : ndarray of float
            3-D speed ``|u|`` along the bed, m/s.
        cosine : ndarray of float
            Cosine ``c`` of the bed slope (1 in reference-plane mode).
        shear_stress : ndarray of float or None
            Basal shear stress ``tau_b``, Pa, if :attr:`needs_shear_stress`.
        bed_density : float
            Bulk density of the bed, kg/m^3.
        nodes : ndarray of int
            The nodes, for the parameters given as maps (one value per node).
        """
        raise NotImplementedError

    def check_maps(self, n_nodes):
        """Raise ValueError if a parameter map does not have one value per node."""
        check_map_sizes(self._values, n_nodes, "entrainment map")

    def _at(self, name, nodes):
        """Parameter ``name`` at ``nodes``: its one value, or the map's values there."""
        values = self._values[name]
        return values if values.size == 1 else values[nodes]


class McDougallHungr(Entrainment, name="hungr"):
    """Entrainment at a rate that grows with depth and speed (McDougall & Hungr 2005).

    The bed-normal erosion velocity is ``E_s h |u|`` (``h`` the bed-normal
    thickness of the flow), so that a flow of uniform speed that erodes a
    bed of its own density grows in volume as ``exp(E_s s)`` over the
    distance ``s`` it travels. Measured vertically the bed is lowered at
    ``E_s h |u| / c = E_s H |u|``. A bed denser than the flow adds
    ``rho_bed / rho_flow`` times that thickness to the flow.

    Parameters
    ----------
    growth_rate : float or array_like of float, optional
        Growth rate ``E_s``, 1/m, >= 0 (a map of one value per node is an
        erodibility map). McDougall & Hungr back-analyse values of about
        0.001 - 0.01 1/m.
    bed_density : float or None, optional
        Bulk density of the bed, kg/m^3; None (default) is the flow's.

    References
    ----------
    McDougall, S., Hungr, O. (2005). Dynamic modelling of entrainment in
    rapid landslides. Canadian Geotechnical Journal 42(5), 1437-1448.
    https://doi.org/10.1139/t05-064

    Examples
    --------
    One metre of flow at 10 m/s with ``E_s = 0.01`` 1/m lowers the bed at
    0.1 m/s:

    >>> law = McDougallHungr(growth_rate=0.01)
    >>> law.erosion_rate(np.array([1.0]), np.array([10.0]), np.ones(1), None, 2000.0, [0])
    array([0.1])
    """

    declared_parameters = (
        Parameter("growth_rate", "m-1", 0.005, non_negative_values, "Entrainment growth rate E_s"),
        BED_DENSITY,
    )

    def erosion_rate(self, thickness, speed, cosine, shear_stress, bed_density, nodes):
        return self._at("growth_rate", nodes) * thickness * speed


class ShearStressEntrainment(Entrainment, name="shear_stress"):
    """Entrainment where the basal shear stress exceeds a critical one (AvaFrame com1DFA).

    The mass eroded per unit bed area and time is
    ``(tau_b - tau_c) |u| / e_b`` where ``tau_b > tau_c``, else 0: the power
    that the basal shear stress in excess of the bed's strength ``tau_c``
    spends per unit bed area, divided by the energy ``e_b`` that eroding one
    kilogram of bed takes (Tonnel et al. 2023, Sect. 2.4 and the com1DFA
    theory documentation). Measured vertically the bed is lowered at
    ``(tau_b - tau_c) |u| / (e_b rho_bed c)``.

    ``tau_b`` is what the basal law applied in the step, whatever the law:
    ``rho_flow h |U*| (1 - f) / dt`` from the implicit friction projection
    (``|U*|`` the predicted speed, ``f`` the friction factor, ``h`` the
    bed-normal thickness; see :mod:`landlab_granularflow.rheology.basal`).

    Parameters
    ----------
    critical_shear_stress : float or array_like of float, optional
        Shear stress ``tau_c`` below which the bed does not erode, Pa, >= 0
        (default 1000 Pa).
    erosion_energy : float or array_like of float, optional
        Specific erosion energy ``e_b``, J/kg, > 0 (default 5000 J/kg). Both
        defaults are illustrative; calibrate them for a site.
    bed_density : float or None, optional
        Bulk density of the bed, kg/m^3; None (default) is the flow's.

    References
    ----------
    Tonnel, M., Wirbel, A., Oesterle, F., Fischer, J.-T. (2023). AvaFrame
    com1DFA (v1.3): a thickness-integrated computational avalanche module -
    theory, numerics, and testing. Geoscientific Model Development 16,
    7013-7035. https://doi.org/10.5194/gmd-16-7013-2023

    AvaFrame, com1DFA theory: entrainment.
    https://docs.avaframe.org/en/latest/theoryCom1DFA.html

    Examples
    --------
    A shear stress of 3 kPa on a bed of 1 kPa strength, at 5 m/s, with
    ``e_b = 5000`` J/kg erodes 2 kg/m^2/s, 1 mm/s of a bed of 2000 kg/m^3;
    below the strength nothing erodes:

    >>> law = ShearStressEntrainment(critical_shear_stress=1000.0, erosion_energy=5000.0)
    >>> law.erosion_rate(None, np.full(2, 5.0), np.ones(2), np.array([3000.0, 900.0]),
    ...                  2000.0, [0, 1])
    array([0.001, 0.   ])
    """

    needs_shear_stress = True
    declared_parameters = (
        Parameter(
            "critical_shear_stress", "Pa", 1000.0, non_negative_values,
            "Critical basal shear stress of entrainment tau_c",
        ),
        Parameter(
            "erosion_energy", "J kg-1", 5000.0, positive_values,
            "Specific erosion energy e_b",
        ),
        BED_DENSITY,
    )  # fmt: skip

    def erosion_rate(self, thickness, speed, cosine, shear_stress, bed_density, nodes):
        excess = np.maximum(shear_stress - self._at("critical_shear_stress", nodes), 0.0)
        return excess * speed / (self._at("erosion_energy", nodes) * bed_density * cosine)


def parameter_names():
    """Names of the parameters that a registered entrainment law declares.

    Examples
    --------
    >>> sorted(parameter_names())
    ['bed_density', 'critical_shear_stress', 'erosion_energy', 'growth_rate']
    """
    return {p.name for cls in Entrainment.registry.values() for p in cls.declared_parameters}


def build_entrainment(choice, keywords):
    """The entrainment law of a run, and the keywords left for the other laws.

    Parameters
    ----------
    choice : str, Entrainment or None
        A registered name, a ready law, or None for no entrainment.
    keywords : dict
        The component's law keywords; those that an entrainment law declares
        go to the law chosen by name, the others are returned.

    Returns
    -------
    Entrainment or None, dict

    Raises
    ------
    ValueError
        For an unknown name, or an entrainment parameter that the chosen law
        does not take (any, for None or a law given as an instance).

    Examples
    --------
    >>> law, rest = build_entrainment("hungr", {"growth_rate": 0.01, "voellmy_xi": 500.0})
    >>> law.parameters(), rest
    ({'growth_rate': 0.01, 'bed_density': None}, {'voellmy_xi': 500.0})
    >>> build_entrainment(None, {"growth_rate": 0.01})
    Traceback (most recent call last):
    ...
    ValueError: growth_rate: a parameter of entrainment laws, but entrainment is None; ...
    """
    declared = parameter_names()
    given = {name: value for name, value in keywords.items() if name in declared}
    rest = {name: value for name, value in keywords.items() if name not in declared}
    if choice is None or isinstance(choice, Entrainment):
        if given:
            label = "None" if choice is None else f"{type(choice).__name__}(...)"
            raise ValueError(
                f"{', '.join(sorted(given))}: a parameter of entrainment laws, but entrainment "
                f"is {label}; choose a law by name (entrainment='hungr', ...) to pass it"
            )
        return choice, rest
    try:
        cls = Entrainment.registry[choice]
    except (KeyError, TypeError):
        raise ValueError(
            f"unknown entrainment {choice!r}; choose one of {sorted(Entrainment.registry)}, "
            "None, or pass an Entrainment instance"
        ) from None
    refuse_unknown(
        given, cls.parameter_names(), f"a parameter of entrainment {choice!r}",
        "its parameters are",
    )  # fmt: skip
    return cls(**{name: value for name, value in given.items() if value is not None}), rest


def entrainment_entries(law, read):
    """``read(law)`` with each name prefixed ``entrainment_`` (none for no law).

    Examples
    --------
    >>> entrainment_entries(McDougallHungr(), lambda law: law.parameter_units())
    {'entrainment_growth_rate': 'm-1', 'entrainment_bed_density': 'kg m-3'}
    """
    if law is None:
        return {}
    return {f"entrainment_{name}": value for name, value in read(law).items()}
