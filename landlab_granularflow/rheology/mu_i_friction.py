"""Depth-averaged mu(I) basal friction with the Bagnold basal shear rate."""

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
from .basal_kernels import fill_values
from .basal_kernels import saturating_speed
from .basal_kernels import speed_ratio
from .basal_kernels import value_at
from .parameters import Parameter
from .parameters import fractions
from .parameters import positive_values
from .parameters import scalar_or_map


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
        check_below(low, high, "static_friction_angle", "limiting_friction_angle")
        self._mu_s = tangent(low)
        self._rise = tangent(high) - self._mu_s
        # The Bagnold speed is I times this, times sqrt(N) h^{3/2}: (2/5) sqrt(phi_s) / d.
        self._bagnold = 0.4 * np.sqrt(values["solid_fraction"]) / values["grain_diameter"]
        # U_I = scale sqrt(N) h^{3/2}
        self._scale = values["inertial_number_scale"] * self._bagnold

    def friction_factor(self, inputs, dt, factor):
        self._check_maps(factor.size)
        _mu_i_kernel(
            inputs.speed, inputs.normal_load, inputs.normal_thickness, dt, self._mu_s, self._rise,
            self._scale, factor, inputs.segments,
        )  # fmt: skip

    def static_friction(self, inputs, out):
        self._check_maps(out.size)
        fill_values(self._mu_s, out, inputs.segments)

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


@nb.njit(forceinline=True, **JIT)
def _mu_i_speed(speed, load, h, dt, mu_s, rise, scale):
    """New speed of a mu(I) step; ``U_I = scale h^{3/2} sqrt(N)``."""
    rate = dt * load
    excess = speed - rate * mu_s
    if excess <= 0.0 or h <= 0.0:
        return 0.0
    return saturating_speed(excess, rate * rise, scale * h * math.sqrt(load * h))


@nb.njit(**PARALLEL_JIT)
def _mu_i_kernel(speed, normal_load, thickness, dt, mu_s, rise, scale, factor, segments):
    for k in nb.prange(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        for i in range(start, stop):
            new = _mu_i_speed(
                speed[i], normal_load[i], thickness[i], dt, value_at(mu_s, i), value_at(rise, i),
                value_at(scale, i),
            )  # fmt: skip
            factor[i] = speed_ratio(new, speed[i])
