"""Pouliquen-Forterre friction, with a thickness-dependent static branch."""

import math

import numba as nb
import numpy as np

from ..solver.region import segment_bounds
from ..validate import angle_in_degrees
from .basal import BasalFriction
from .basal import check_below
from .basal import tangent
from .basal_kernels import JIT
from .basal_kernels import PARALLEL_JIT
from .basal_kernels import saturating_speed
from .basal_kernels import speed_ratio
from .basal_kernels import value_at
from .parameters import Parameter
from .parameters import optional
from .parameters import positive_values
from .parameters import scalar_or_map

#: Bisection steps of the slow branch of :class:`PouliquenForterre`; 64
#: halvings of ``[0, U_beta]`` reach the last bit of a double.
_BISECTIONS = 64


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
        check_below(low, high, "zeta1", "zeta2")
        if start is not None:
            check_below(low, start, "zeta1", "zeta3", strict=False)
        self._tan1 = tangent(low)
        self._rise = tangent(high) - tangent(low)
        # Without a start law the kernel is told so and never reads tan3.
        self._tan3 = self._tan1 if start is None else tangent(start)

    def friction_factor(self, inputs, dt, factor):
        self._check_maps(factor.size)
        values = self._values
        _pouliquen_kernel(
            inputs.speed, inputs.normal_load, inputs.normal_thickness, dt, self._tan1,
            self._rise, self._tan3, values["zeta3"] is not None, values["beta"],
            values["characteristic_length"], values["gamma"], factor, inputs.segments,
        )  # fmt: skip

    #: ``mu_start`` depends on the thickness.
    static_friction_varies = True

    def static_friction(self, inputs, out):
        """``mu_start(h)`` (``mu_stop(h)`` without a start law), ``h = c H``."""
        self._check_maps(out.size)
        _pouliquen_static_kernel(
            inputs.thickness, inputs.cosine, self._tan1, self._rise, self._tan3,
            self._values["zeta3"] is not None, self._values["characteristic_length"], out,
            inputs.segments,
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


@nb.njit(forceinline=True, **JIT)
def _pouliquen_static(h, tan1, rise, tan3, has_start, length):
    """``mu_start(h)`` of :class:`PouliquenForterre` (``mu_stop(h)`` without a start law)."""
    mu_stop = tan1 + rise / (1.0 + h / length)
    return tan3 + rise * math.exp(-h / length) if has_start else mu_stop


@nb.njit(**PARALLEL_JIT)
def _pouliquen_static_kernel(
    thickness, cosine, tan1, rise, tan3, has_start, length, out, segments
):  # fmt: skip
    for k in nb.prange(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        for i in range(start, stop):
            out[i] = _pouliquen_static(
                cosine[i] * thickness[i], value_at(tan1, i), value_at(rise, i), value_at(tan3, i),
                has_start, value_at(length, i),
            )  # fmt: skip


@nb.njit(forceinline=True, **JIT)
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


@nb.njit(forceinline=True, **JIT)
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
    fast = saturating_speed(speed - rate * tan1, rate * rise, slow_limit * h / length)
    if fast >= slow_limit:
        return fast
    return _slow_speed(excess, rate * (mu_stop - mu_start), slow_limit, gamma)


@nb.njit(**PARALLEL_JIT)
def _pouliquen_kernel(
    speed, normal_load, thickness, dt, tan1, rise, tan3, has_start, beta, length, gamma,
    factor, segments,
):  # fmt: skip
    for k in nb.prange(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        for i in range(start, stop):
            new = _pouliquen_speed(
                speed[i], normal_load[i], thickness[i], dt, value_at(tan1, i), value_at(rise, i),
                value_at(tan3, i), has_start, value_at(beta, i), value_at(length, i),
                value_at(gamma, i),
            )  # fmt: skip
            factor[i] = speed_ratio(new, speed[i])
