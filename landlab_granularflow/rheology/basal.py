"""Basal friction laws, applied as an implicit projection.

After the flux, gravity and pressure update of a stage, the predicted
momentum ``q*`` is scaled by a factor ``f`` in [0, 1] that a basal law
computes from the predicted 3-D speed ``|U*|``, the basal normal load ``N``,
the bed-normal thickness ``h`` and the step ``dt``. For Coulomb friction
``f = max(0, 1 - dt mu N / |U*|)`` (Mangeney-Castelnau et al. 2003): a cell
whose driving force is below ``mu N`` stops exactly and never reverses, and
no regularisation of ``u / |u|`` is needed.

The other laws decelerate the speed at a rate
``D(U) = tau_b / (rho h)`` that grows with the speed. They are implicit in
the *new* speed: the new speed ``U`` solves ``U + dt D(U) = |U*|``, or is 0
where ``|U*| <= dt D(0)`` (the driving force of the step is below the static
friction). ``U`` is never negative, so no law reverses a velocity, every law
is unconditionally stable, and a steady uniform flow of the scheme is the
exact steady flow of the law whatever the step (``D(U) = g sin(theta)``).

What the solver passes, in both geometries: ``N`` is the bed-normal gravity
``g_n`` (``g cos(theta)``), plus the centripetal acceleration on curved beds
where that option is on, and ``h`` is the bed-normal thickness (``c H`` for a
vertical thickness ``H`` on a bed of slope cosine ``c``). The basal normal
stress is ``sigma_n = rho N h``, and ``rho H`` times a deceleration is a force
per unit horizontal area.

A law is a small object with declared parameters (see
:mod:`~landlab_granularflow.rheology.parameters`) and one method,
:meth:`BasalFriction.friction_factor`, on whole arrays. Each numeric
parameter of the laws here is a scalar or an array of one value per node (a
map).
"""

import math

import numba as nb
import numpy as np

from ..solver.region import segment_bounds
from ..validate import angle_in_degrees
from ..validate import positive
from ._selectable import Selectable
from .parameters import BASAL_FRICTION_ANGLE
from .parameters import DeclaredParameters
from .parameters import Parameter
from .parameters import fractions
from .parameters import optional
from .parameters import positive_values
from .parameters import scalar_or_map

_JIT = {"cache": True, "nogil": True}
_PAR = {"cache": True, "nogil": True, "parallel": True}

#: Bisection steps of the slow branch of :class:`PouliquenForterre`; 64
#: halvings of ``[0, U_beta]`` reach the last bit of a double.
_BISECTIONS = 64


class BasalFriction(Selectable, DeclaredParameters):
    """Interface of a basal friction law.

    A subclass declared with ``name="..."`` can be selected by that string;
    its ``declared_parameters`` give its constructor and :meth:`parameters`
    (:class:`~landlab_granularflow.rheology.parameters.DeclaredParameters`).
    """

    registry = {}

    #: True if :meth:`static_friction` depends on the thickness (the solver
    #: then asks for it before every sweep, else once).
    static_friction_varies = False

    def friction_factor(self, speed, normal_load, thickness, dt, factor, segments):
        """Fill ``factor`` with the momentum scaling of the implicit friction step.

        Only the nodes of ``segments`` are needed (the other entries are
        never read).

        Parameters
        ----------
        speed : ndarray of float, shape (n_nodes,)
            Predicted 3-D speed ``|U*|`` without friction, m/s.
        normal_load : ndarray of float, shape (n_nodes,)
            Basal normal load ``N = sigma_n / (rho h)``: the bed-normal
            gravity, with the centripetal term where enabled, m/s^2. ``rho H
            N`` is the normal force per unit horizontal area (``H`` the
            vertical thickness).
        thickness : ndarray of float, shape (n_nodes,)
            Predicted bed-normal thickness ``h``, m.
        dt : float
            Step, s.
        factor : ndarray of float, shape (n_nodes,)
            Output factor in [0, 1]; 0 where the speed is 0.
        segments : ndarray of int, shape (n_segments, 2)
            ``(start, stop)`` ranges of the nodes to fill (the solver's
            active region; :func:`~landlab_granularflow.solver.region.every_node`
            covers a whole array).
        """
        raise NotImplementedError

    def static_friction(self, thickness, cosine, out, segments):
        """Fill ``out`` with the friction coefficient of material at rest.

        The ratio ``mu_0`` of the basal shear stress the bed can hold to the
        normal stress, for material that does not move: a layer at rest
        starts to move (a face between cells at rest yields) only where the
        driving stress exceeds ``mu_0`` times the normal stress. It is the
        limit of the law's ``tau_b / sigma_n`` as the speed goes to zero.

        Parameters
        ----------
        thickness : ndarray of float, shape (n_nodes,)
            Vertical thickness ``H``, m.
        cosine : ndarray of float, shape (n_nodes,)
            Cosine of the bed slope (the bed-normal thickness is ``c H``).
        out : ndarray of float, shape (n_nodes,)
            Output coefficients.
        segments : ndarray of int, shape (n_segments, 2)
            ``(start, stop)`` ranges of the nodes to fill.
        """
        raise NotImplementedError

    def _check_maps(self, n_nodes):
        """Raise ValueError if a parameter map does not have one value per node."""
        for key, value in self._values.items():
            if isinstance(value, np.ndarray) and value.size not in (1, n_nodes):
                raise ValueError(
                    f"basal friction map {key} has {value.size} values for {n_nodes} nodes"
                )


class Coulomb(BasalFriction, name="coulomb"):
    """Coulomb friction, ``tau_b = tan(delta) sigma_n`` along the velocity.

    Parameters
    ----------
    basal_friction_angle : float or array_like of float
        Basal friction angle ``delta``, degrees, in [0, 90); an array of one
        value per node is a friction map.

    Examples
    --------
    A cell moving at 1 m/s with a normal load of 9.81 m/s^2 and
    ``tan(delta) = 0.5`` loses 0.4905 m/s in 0.1 s; one at 0.1 m/s stops:

    >>> import numpy as np
    >>> from landlab_granularflow.solver.region import every_node
    >>> law = Coulomb(basal_friction_angle=np.degrees(np.arctan(0.5)))
    >>> factor = np.empty(2)
    >>> law.friction_factor(np.array([1.0, 0.1]), np.full(2, 9.81), None, 0.1, factor,
    ...                     every_node(2))
    >>> factor
    array([0.5095, 0.    ])
    """

    declared_parameters = (BASAL_FRICTION_ANGLE,)

    def __init__(self, **values):
        super().__init__(**values)
        self._mu = _tangent(self._values["basal_friction_angle"])

    @property
    def coefficient(self):
        """``mu = tan(delta)`` (scalar, or one value per node)."""
        return scalar_or_map(self._mu)

    def friction_factor(self, speed, normal_load, thickness, dt, factor, segments):
        self._check_maps(speed.size)
        _coulomb_kernel(speed, normal_load, self._mu, dt, factor, segments)

    def static_friction(self, thickness, cosine, out, segments):
        self._check_maps(out.size)
        _fill_values(self._mu, out, segments)


class Voellmy(BasalFriction, name="voellmy"):
    """Voellmy(-Salm) friction: Coulomb plus a turbulent drag ``g |u|^2 / xi``.

    ``tau_b / rho = tan(delta) N h + g |u|^2 / xi`` along the velocity
    (Voellmy 1955; Christen et al. 2010, Cold Reg. Sci. Technol. 63:1,
    doi:10.1016/j.coldregions.2010.04.005). Both parts are implicit in the
    new speed: ``U + dt tan(delta) N + dt g U^2 / (xi h) = |U*|``, a
    quadratic whose positive root is taken (0 where ``|U*| <= dt tan(delta)
    N``, which is how a cell stops).

    Parameters
    ----------
    basal_friction_angle : float or array_like of float, optional
        Angle ``delta`` of the Coulomb part, degrees, in [0, 90); ``mu =
        tan(delta)``. Snow avalanches: ``mu`` 0.15-0.30 (8.5-16.7 degrees);
        rock avalanches ``mu`` about 0.1 (DAN3D practice).
    voellmy_xi : float or array_like of float, optional
        Turbulence coefficient ``xi`` > 0, m/s^2. Snow: 1000-3000 m/s^2;
        rock avalanches about 500 m/s^2. The default, 1000 m/s^2, is the
        low end for snow.
    gravity : float, optional
        Gravitational acceleration in the turbulent term, m/s^2; keep it
        equal to the component's.

    Examples
    --------
    The steady speed of a 2 m layer on a 30 degree slope with ``mu = 0.2``
    and ``xi = 500 m/s^2`` is ``sqrt(xi h (sin(theta) - mu cos(theta)))``:

    >>> import numpy as np
    >>> law = Voellmy(basal_friction_angle=np.degrees(np.arctan(0.2)), voellmy_xi=500.0)
    >>> round(float(law.steady_speed(2.0, 30.0)), 4)
    18.0775

    A cell at 20 m/s, 2 m thick, with ``N = 9.81 m/s^2``, over 0.1 s:
    ``U + 0.1 (0.2 * 9.81 + 9.81 U^2 / (500 * 2)) = 20`` gives ``U = 19.4333 m/s``.
    A cell at 0.1 m/s stops:

    >>> from landlab_granularflow.solver.region import every_node
    >>> factor = np.empty(2)
    >>> law.friction_factor(np.array([20.0, 0.1]), np.full(2, 9.81), np.full(2, 2.0), 0.1,
    ...                     factor, every_node(2))
    >>> np.round(20.0 * factor, 4)
    array([19.4333,  0.    ])
    """

    declared_parameters = (
        BASAL_FRICTION_ANGLE,
        Parameter("voellmy_xi", "m s-2", 1000.0, positive_values,
                  "Voellmy turbulence coefficient xi"),
        Parameter("gravity", "m s-2", 9.81, positive, "Gravitational acceleration"),
    )  # fmt: skip

    def __init__(self, **values):
        super().__init__(**values)
        self._mu = _tangent(self._values["basal_friction_angle"])
        self._xi = self._values["voellmy_xi"]
        self._drag = self._values["gravity"] / self._xi

    def friction_factor(self, speed, normal_load, thickness, dt, factor, segments):
        self._check_maps(speed.size)
        _voellmy_kernel(speed, normal_load, thickness, dt, self._mu, self._drag, factor, segments)

    def static_friction(self, thickness, cosine, out, segments):
        self._check_maps(out.size)
        _fill_values(self._mu, out, segments)

    def steady_speed(self, thickness, slope):
        """Speed of the steady uniform flow of thickness ``h`` on slope ``theta``.

        ``u = sqrt(xi h (sin(theta) - mu cos(theta)))``, 0 where ``tan(theta)
        <= mu``.

        Parameters
        ----------
        thickness : float or array_like of float
            Bed-normal thickness ``h``, m.
        slope : float or array_like of float
            Slope angle ``theta``, degrees.

        Returns
        -------
        float or ndarray of float
            Depth-averaged speed, m/s.
        """
        theta = np.radians(slope)
        drive = np.maximum(np.sin(theta) - scalar_or_map(self._mu) * np.cos(theta), 0.0)
        return np.sqrt(scalar_or_map(self._xi) * np.asarray(thickness, dtype=float) * drive)


class PouliquenForterre(BasalFriction, name="pouliquen_forterre"):
    """Pouliquen-Forterre friction with a thickness-dependent static branch.

    With ``Fr = |u| / sqrt(N h)`` and ``Delta = tan(zeta2) - tan(zeta1)``
    (Pouliquen & Forterre 2002, J. Fluid Mech. 453:133,
    doi:10.1017/S0022112001006796)::

        mu_stop(h)  = tan(zeta1) + Delta / (1 + h / L)
        mu_start(h) = tan(zeta3) + Delta exp(-h / L)       (mu_stop if zeta3 is None)
        Fr >= beta:  mu = tan(zeta1) + Delta / (1 + beta h / (L Fr))
        Fr <  beta:  mu = mu_start + (mu_stop - mu_start) (Fr / beta)^gamma

    and ``tau_b / rho = mu N h``. The two branches meet at ``Fr = beta``
    (``mu = mu_stop``). A steady uniform flow on a slope ``theta`` obeys the
    flow rule ``Fr = beta h / h_stop(theta)``, with ``h_stop(theta) = L
    (tan(zeta2) - tan(theta)) / (tan(theta) - tan(zeta1))``, and a layer
    thinner than ``h_stop(theta)`` stops.

    The friction is implicit in the new speed ``U``: ``U + dt mu(U, h) N =
    |U*|``. Writing the dynamic branch as ``tan(zeta1) + Delta U / (U +
    U_L)``, ``U_L = beta h sqrt(N h) / L``, keeps it bounded for ``h -> 0``
    and makes its step a quadratic; the slow branch ``U < beta sqrt(N h)``
    is solved by bisection (it has one root there). A cell stops exactly
    where ``|U*| <= dt mu_start(h) N``.

    Parameters
    ----------
    zeta1 : float or array_like of float, optional
        Angle ``zeta1`` at which thick layers stop, degrees.
    zeta2 : float or array_like of float, optional
        Angle ``zeta2`` > ``zeta1`` reached for thin or fast layers, degrees.
    zeta3 : float or array_like of float or None, optional
        Start angle ``zeta3 >= zeta1`` of thick layers at rest, degrees; None
        (default) takes ``mu_start = mu_stop``, a law without hysteresis.
        Keep ``mu_start >= mu_stop`` at every thickness of interest: with
        ``tan(zeta3) - tan(zeta1) < 0.204 Delta`` the exponential start law
        lies below ``mu_stop`` for ``h`` near ``2.5 L`` and such layers creep.
    beta : float or array_like of float, optional
        Froude number coefficient ``beta`` > 0 of the flow rule.
    characteristic_length : float or array_like of float, optional
        Length ``L`` > 0 of the ``h_stop`` curve, m (it scales with the grain
        size; 0.01 m in OpenFOAM's snow tutorial).
    gamma : float or array_like of float, optional
        Exponent ``gamma`` > 0 of the slow branch (OpenFOAM uses 1e-3).

    Notes
    -----
    The defaults are Gray & Edwards' (2014, J. Fluid Mech. 755:503) glass
    beads: ``tan(zeta1) = 0.381863`` (20.9 degrees), ``tan(zeta2) = 0.643468``
    (32.76 degrees), ``beta = 0.136``, ``L = 0.825 mm``. OpenFOAM's default set
    is ``zeta1, zeta2, zeta3 = 21, 30.7, 22.2`` degrees, ``beta = 0.136``,
    ``gamma = 1e-3``.

    Examples
    --------
    Glass beads on a 29 degree slope: ``h_stop = 0.4265 mm``, and a 3.19914 mm
    layer flows at ``Fr = 1.0200``, 0.16899 m/s:

    >>> law = PouliquenForterre()
    >>> round(float(law.stopping_thickness(29.0)) * 1e3, 4)
    0.4265
    >>> round(float(law.steady_speed(3.19914e-3, 29.0)), 5)
    0.16899

    A layer thinner than ``h_stop`` has no steady flow:

    >>> float(law.steady_speed(0.4e-3, 29.0))
    0.0
    """

    declared_parameters = (
        Parameter("zeta1", "degree", 20.9, angle_in_degrees, "Angle at which thick layers stop"),
        Parameter("zeta2", "degree", 32.76, angle_in_degrees,
                  "Angle reached by thin or fast layers"),
        Parameter("zeta3", "degree", None, optional(angle_in_degrees),
                  "Angle at which thick layers at rest start"),
        Parameter("beta", "1", 0.136, positive_values,
                  "Froude number coefficient of the flow rule"),
        Parameter("characteristic_length", "m", 0.825e-3, positive_values,
                  "Length of the h_stop curve"),
        Parameter("gamma", "1", 1e-3, positive_values, "Exponent of the slow branch"),
    )  # fmt: skip

    def __init__(self, **values):
        super().__init__(**values)
        low, high, start = (self._values[key] for key in ("zeta1", "zeta2", "zeta3"))
        _check_below(low, high, "zeta1", "zeta2")
        if start is not None:
            _check_below(low, start, "zeta1", "zeta3", strict=False)
        self._tan1 = _tangent(low)
        self._rise = _tangent(high) - _tangent(low)
        # Without a start law the kernel is told so and never reads tan3.
        self._tan3 = self._tan1 if start is None else _tangent(start)

    def friction_factor(self, speed, normal_load, thickness, dt, factor, segments):
        self._check_maps(speed.size)
        values = self._values
        _pouliquen_kernel(
            speed, normal_load, thickness, dt, self._tan1, self._rise, self._tan3,
            values["zeta3"] is not None, values["beta"], values["characteristic_length"],
            values["gamma"], factor, segments,
        )  # fmt: skip

    #: ``mu_start`` depends on the thickness.
    static_friction_varies = True

    def static_friction(self, thickness, cosine, out, segments):
        """``mu_start(h)`` (``mu_stop(h)`` without a start law), ``h = c H``."""
        self._check_maps(out.size)
        _pouliquen_static_kernel(
            thickness, cosine, self._tan1, self._rise, self._tan3,
            self._values["zeta3"] is not None, self._values["characteristic_length"], out,
            segments,
        )  # fmt: skip

    def stopping_thickness(self, slope):
        """Thickness ``h_stop(theta)`` below which a layer on slope ``theta`` stops.

        ``L (tan(zeta2) - tan(theta)) / (tan(theta) - tan(zeta1))``: infinite
        for ``theta <= zeta1`` (every layer stops) and 0 for ``theta >=
        zeta2`` (none does).

        Parameters
        ----------
        slope : float or array_like of float
            Slope angle ``theta``, degrees.

        Returns
        -------
        float or ndarray of float
            ``h_stop``, m.

        Examples
        --------
        >>> law = PouliquenForterre()
        >>> [round(float(law.stopping_thickness(t)) * 1e3, 3) for t in (22, 26, 30)]
        [8.913, 1.214, 0.279]
        """
        tan = np.tan(np.radians(slope))
        excess = tan - scalar_or_map(self._tan1)
        deficit = scalar_or_map(self._tan1 + self._rise) - tan
        length = scalar_or_map(self._values["characteristic_length"])
        with np.errstate(divide="ignore"):
            h_stop = np.where(excess > 0.0, length * np.maximum(deficit, 0.0) / excess, np.inf)
        return h_stop[()]

    def steady_speed(self, thickness, slope, gravity=9.81):
        """Speed of the steady uniform flow of thickness ``h`` on slope ``theta``.

        The flow rule ``Fr = beta h / h_stop(theta)``: ``u = beta h sqrt(g h
        cos(theta)) / h_stop(theta)`` for ``h >= h_stop``, 0 for thinner
        layers (they stop), infinite for ``theta >= zeta2`` (no steady flow).

        Parameters
        ----------
        thickness : float or array_like of float
            Bed-normal thickness ``h``, m.
        slope : float or array_like of float
            Slope angle ``theta``, degrees.
        gravity : float, optional
            Gravitational acceleration, m/s^2.

        Returns
        -------
        float or ndarray of float
            Depth-averaged speed, m/s.
        """
        h = np.asarray(thickness, dtype=float)
        h_stop = self.stopping_thickness(slope)
        froude = np.divide(
            scalar_or_map(self._values["beta"]) * h, h_stop,
            out=np.full(np.broadcast(h, h_stop).shape, np.inf), where=h_stop > 0.0,
        )  # fmt: skip
        u = froude * np.sqrt(gravity * np.cos(np.radians(slope)) * h)
        return np.where(h >= h_stop, u, 0.0)[()]


class MuIFriction(BasalFriction, name="mu_i"):
    """Depth-averaged mu(I) friction with the Bagnold basal shear rate.

    With the shear rate ``(5/2) |u| / h`` of a Bagnold profile and the basal
    pressure ``p_b = rho N h`` (Jop, Forterre & Pouliquen
    2006, Nature 441:727, doi:10.1038/nature04801)::

        I  = (5/2) |u| d / (h sqrt(phi_s N h))
        mu = mu_s + (mu_2 - mu_s) / (1 + I_0 / I)

    and ``tau_b / rho = mu N h``. The bulk density is ``rho = phi_s rho_s``,
    so ``p_b / rho_s = phi_s N h`` and the grain density ``rho_s`` drops out.
    The steady uniform flow on a slope ``theta`` has ``I = I_theta = I_0
    (tan(theta) - mu_s) / (mu_2 - tan(theta))`` and the Bagnold speed ``u =
    (2/5) I_theta sqrt(phi_s g cos(theta)) h^{3/2} / d``.

    Regularisation: ``I / (I + I_0)`` is written ``U / (U + U_I)`` with ``U_I
    = (2/5) I_0 h sqrt(phi_s N h) / d``, so ``mu`` stays in ``[mu_s, mu_2]``
    for every ``h >= 0`` and speed (``mu -> mu_2`` as ``h -> 0``, ``mu ->
    mu_s`` at rest) and no cut-off ``I_min`` is needed. The friction is
    implicit in the new speed, a quadratic: ``U + dt mu(U) N = |U*|``. A cell
    stops exactly where ``|U*| <= dt mu_s N``.

    Parameters
    ----------
    static_friction_angle : float or array_like of float, optional
        ``arctan(mu_s)``, degrees.
    limiting_friction_angle : float or array_like of float, optional
        ``arctan(mu_2)`` > ``arctan(mu_s)``, degrees.
    inertial_number_scale : float or array_like of float, optional
        ``I_0`` > 0.
    grain_diameter : float or array_like of float, optional
        ``d`` > 0, m.
    solid_fraction : float or array_like of float, optional
        ``phi_s`` in (0, 1].

    Notes
    -----
    The defaults are Jop et al.'s glass beads (2005, J. Fluid Mech. 541:167):
    ``mu_s = tan(20.9 deg) = 0.38186``, ``mu_2 = tan(32.76 deg) = 0.64347``,
    ``I_0 = 0.279``, ``d = 0.5 mm``, ``phi_s = 0.6`` (``rho_s = 2450
    kg/m^3``, so ``rho = 1470 kg/m^3``).

    Examples
    --------
    Steady flows of 5 mm of glass beads:

    >>> law = MuIFriction()
    >>> [round(float(law.steady_inertial_number(t)), 5) for t in (22, 25, 28)]
    [0.02582, 0.13299, 0.37408]
    >>> [round(float(law.steady_speed(5e-3, t)), 5) for t in (22, 25, 28)]
    [0.01706, 0.08688, 0.24121]
    """

    declared_parameters = (
        Parameter("static_friction_angle", "degree", 20.9, angle_in_degrees,
                  "Static friction angle"),
        Parameter("limiting_friction_angle", "degree", 32.76, angle_in_degrees,
                  "Friction angle at large inertial numbers"),
        Parameter("inertial_number_scale", "1", 0.279, positive_values,
                  "Inertial number scale I_0"),
        Parameter("grain_diameter", "m", 0.5e-3, positive_values, "Grain diameter"),
        Parameter("solid_fraction", "1", 0.6, fractions, "Solid volume fraction"),
    )  # fmt: skip

    def __init__(self, **values):
        super().__init__(**values)
        values = self._values
        low, high = values["static_friction_angle"], values["limiting_friction_angle"]
        _check_below(low, high, "static_friction_angle", "limiting_friction_angle")
        self._mu_s = _tangent(low)
        self._rise = _tangent(high) - self._mu_s
        # The Bagnold speed is I times this, times sqrt(N) h^{3/2}: (2/5) sqrt(phi_s) / d.
        self._bagnold = 0.4 * np.sqrt(values["solid_fraction"]) / values["grain_diameter"]
        # U_I = scale sqrt(N) h^{3/2}
        self._scale = values["inertial_number_scale"] * self._bagnold

    def friction_factor(self, speed, normal_load, thickness, dt, factor, segments):
        self._check_maps(speed.size)
        _mu_i_kernel(
            speed, normal_load, thickness, dt, self._mu_s, self._rise, self._scale, factor,
            segments,
        )  # fmt: skip

    def static_friction(self, thickness, cosine, out, segments):
        self._check_maps(out.size)
        _fill_values(self._mu_s, out, segments)

    def steady_inertial_number(self, slope):
        """Inertial number ``I_theta`` of the steady uniform flow on slope ``theta``.

        ``I_0 (tan(theta) - mu_s) / (mu_2 - tan(theta))``: 0 for ``tan(theta)
        <= mu_s``, infinite for ``tan(theta) >= mu_2`` (no steady flow).

        Parameters
        ----------
        slope : float or array_like of float
            Slope angle ``theta``, degrees.

        Returns
        -------
        float or ndarray of float
        """
        tan = np.tan(np.radians(slope))
        excess = np.maximum(tan - scalar_or_map(self._mu_s), 0.0)
        deficit = scalar_or_map(self._mu_s + self._rise) - tan
        i_0 = scalar_or_map(self._values["inertial_number_scale"])
        with np.errstate(divide="ignore"):
            return np.where(deficit > 0.0, i_0 * excess / deficit, np.inf)[()]

    def steady_speed(self, thickness, slope, gravity=9.81):
        """Bagnold speed of the steady uniform flow of thickness ``h`` on slope ``theta``.

        ``u = (2/5) I_theta sqrt(phi_s g cos(theta)) h^{3/2} / d``.

        Parameters
        ----------
        thickness : float or array_like of float
            Bed-normal thickness ``h``, m.
        slope : float or array_like of float
            Slope angle ``theta``, degrees.
        gravity : float, optional
            Gravitational acceleration, m/s^2.

        Returns
        -------
        float or ndarray of float
            Depth-averaged speed, m/s.
        """
        h = np.asarray(thickness, dtype=float)
        g_n = gravity * np.cos(np.radians(slope))
        speed_per_i = scalar_or_map(self._bagnold) * np.sqrt(g_n) * h**1.5
        return (self.steady_inertial_number(slope) * speed_per_i)[()]


def _tangent(angle):
    """``tan`` of angles in degrees, as a 1-d array (size 1 for a scalar)."""
    return np.atleast_1d(np.tan(np.radians(angle)))


def _check_below(low, high, low_name, high_name, strict=True):
    """Raise ValueError unless ``low < high`` (``<=`` if not strict) at every node."""
    low, high = np.broadcast_arrays(low, high)
    ordered = np.less(low, high) if strict else np.less_equal(low, high)
    if not np.all(ordered):
        first = np.flatnonzero(~ordered)[0]
        raise ValueError(
            f"{low_name} must be {'<' if strict else '<='} {high_name} (got "
            f"{low_name} = {float(low.flat[first])!r}, {high_name} = {float(high.flat[first])!r})"
        )


@nb.njit(inline="always", **_JIT)
def _at(values, i):
    """Node ``i``'s value of a parameter stored as one value or one per node."""
    return values[0] if values.size == 1 else values[i]


@nb.njit(**_PAR)
def _fill_values(values, out, segments):
    """``out`` at the segments' nodes: a parameter of one value or one per node."""
    for k in nb.prange(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        for i in range(start, stop):
            out[i] = _at(values, i)


@nb.njit(forceinline=True, **_JIT)
def _pouliquen_static(h, tan1, rise, tan3, has_start, length):
    """``mu_start(h)`` of :class:`PouliquenForterre` (``mu_stop(h)`` without a start law)."""
    mu_stop = tan1 + rise / (1.0 + h / length)
    return tan3 + rise * math.exp(-h / length) if has_start else mu_stop


@nb.njit(**_PAR)
def _pouliquen_static_kernel(
    thickness, cosine, tan1, rise, tan3, has_start, length, out, segments
):  # fmt: skip
    for k in nb.prange(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        for i in range(start, stop):
            out[i] = _pouliquen_static(
                cosine[i] * thickness[i], _at(tan1, i), _at(rise, i), _at(tan3, i), has_start,
                _at(length, i),
            )  # fmt: skip


@nb.njit(forceinline=True, **_JIT)
def _ratio(new_speed, speed):
    """Momentum factor that takes ``speed`` to ``new_speed`` (0 at rest)."""
    return new_speed / speed if speed > 0.0 else 0.0


@nb.njit(forceinline=True, **_JIT)
def _saturating_speed(excess, rise, scale):
    """Speed ``U >= 0`` with ``U + rise U / (U + scale) = excess`` (``excess > 0``).

    The implicit step of a friction ``mu_a + Delta U / (U + scale)``, with
    ``excess = |U*| - dt N mu_a`` and ``rise = dt N Delta``: the positive
    root of ``U^2 + (scale + rise - excess) U - excess scale = 0``, in the
    form without cancellation. ``scale = 0`` gives ``max(excess - rise, 0)``.
    """
    b = scale + rise - excess
    root = math.sqrt(b * b + 4.0 * excess * scale)
    return 2.0 * excess * scale / (b + root) if b > 0.0 else 0.5 * (root - b)


@nb.njit(**_PAR)
def _coulomb_kernel(speed, normal_load, mu, dt, factor, segments):
    uniform = mu.size == 1
    for k in nb.prange(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        for i in range(start, stop):
            s = speed[i]
            if s > 0.0:
                m = mu[0] if uniform else mu[i]
                factor[i] = max(0.0, 1.0 - dt * m * normal_load[i] / s)
            else:
                factor[i] = 0.0


@nb.njit(forceinline=True, **_JIT)
def _voellmy_speed(speed, load, thickness, dt, mu, drag):
    """New speed of a Voellmy step; ``drag = g / xi``."""
    excess = speed - dt * mu * load
    if excess <= 0.0 or thickness <= 0.0:
        return 0.0
    # U + a U^2 = excess, a = dt g / (xi h)
    a = dt * drag / thickness
    return 2.0 * excess / (1.0 + math.sqrt(1.0 + 4.0 * a * excess))


@nb.njit(**_PAR)
def _voellmy_kernel(speed, normal_load, thickness, dt, mu, drag, factor, segments):
    for k in nb.prange(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        for i in range(start, stop):
            new = _voellmy_speed(
                speed[i], normal_load[i], thickness[i], dt, _at(mu, i), _at(drag, i)
            )
            factor[i] = _ratio(new, speed[i])


@nb.njit(forceinline=True, **_JIT)
def _slow_speed(excess, change, slow_limit, gamma):
    """Speed ``U`` in ``[0, slow_limit)`` with ``U + change (U / slow_limit)^gamma = excess``.

    The slow branch of the Pouliquen-Forterre step, ``change = dt N
    (mu_stop - mu_start)``. The left side is convex (``change < 0``) or
    increasing, negative at 0 and positive at ``slow_limit``, so the root is
    unique; bisection keeps the lower end, a speed never above the root.
    """
    if change == 0.0:
        return excess
    low = 0.0
    high = slow_limit
    for _ in range(_BISECTIONS):
        middle = 0.5 * (low + high)
        if middle + change * (middle / slow_limit) ** gamma < excess:
            low = middle
        else:
            high = middle
    return low


@nb.njit(forceinline=True, **_JIT)
def _pouliquen_speed(
    speed, load, h, dt, tan1, rise, tan3, has_start, beta, length, gamma
):  # fmt: skip
    """New speed of a Pouliquen-Forterre step (see :class:`PouliquenForterre`)."""
    if speed <= 0.0 or h <= 0.0:
        return 0.0
    rate = dt * load
    mu_stop = tan1 + rise / (1.0 + h / length)
    mu_start = _pouliquen_static(h, tan1, rise, tan3, has_start, length)
    excess = speed - rate * mu_start
    if excess <= 0.0:
        return 0.0
    slow_limit = beta * math.sqrt(load * h)
    fast = _saturating_speed(speed - rate * tan1, rate * rise, slow_limit * h / length)
    if fast >= slow_limit:
        return fast
    return _slow_speed(excess, rate * (mu_stop - mu_start), slow_limit, gamma)


@nb.njit(**_PAR)
def _pouliquen_kernel(
    speed, normal_load, thickness, dt, tan1, rise, tan3, has_start, beta, length, gamma,
    factor, segments,
):  # fmt: skip
    for k in nb.prange(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        for i in range(start, stop):
            new = _pouliquen_speed(
                speed[i], normal_load[i], thickness[i], dt, _at(tan1, i), _at(rise, i),
                _at(tan3, i), has_start, _at(beta, i), _at(length, i), _at(gamma, i),
            )  # fmt: skip
            factor[i] = _ratio(new, speed[i])


@nb.njit(forceinline=True, **_JIT)
def _mu_i_speed(speed, load, h, dt, mu_s, rise, scale):
    """New speed of a mu(I) step; ``U_I = scale h^{3/2} sqrt(N)``."""
    rate = dt * load
    excess = speed - rate * mu_s
    if excess <= 0.0 or h <= 0.0:
        return 0.0
    return _saturating_speed(excess, rate * rise, scale * h * math.sqrt(load * h))


@nb.njit(**_PAR)
def _mu_i_kernel(speed, normal_load, thickness, dt, mu_s, rise, scale, factor, segments):
    for k in nb.prange(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        for i in range(start, stop):
            new = _mu_i_speed(
                speed[i], normal_load[i], thickness[i], dt, _at(mu_s, i), _at(rise, i),
                _at(scale, i),
            )  # fmt: skip
            factor[i] = _ratio(new, speed[i])
