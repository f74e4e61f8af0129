"""Coulomb friction and the Voellmy(-Salm) law, Coulomb plus a turbulent drag."""

import math

import numba as nb
import numpy as np

from ..solver.region import segment_bounds
from ..validate import positive
from .basal import BasalFriction
from .basal import tangent
from .basal_kernels import JIT
from .basal_kernels import PARALLEL_JIT
from .basal_kernels import fill_values
from .basal_kernels import speed_ratio
from .basal_kernels import value_at
from .parameters import BASAL_FRICTION_ANGLE
from .parameters import Parameter
from .parameters import positive_values
from .parameters import scalar_or_map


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
    >>> from landlab_granularflow.rheology import LawInputs
    >>> from landlab_granularflow.solver.region import every_node
    >>> law = Coulomb(basal_friction_angle=np.degrees(np.arctan(0.5)))
    >>> factor = np.empty(2)
    >>> inputs = LawInputs(every_node(2), speed=np.array([1.0, 0.1]),
    ...                    normal_load=np.full(2, 9.81))
    >>> law.friction_factor(inputs, 0.1, factor)
    >>> factor
    array([0.5095, 0.    ])
    """

    declared_parameters = (BASAL_FRICTION_ANGLE,)

    def __init__(self, **values):
        super().__init__(**values)
        self._mu = tangent(self._values["basal_friction_angle"])

    @property
    def coefficient(self):
        """``mu = tan(delta)`` (scalar, or one value per node)."""
        return scalar_or_map(self._mu)

    def friction_factor(self, inputs, dt, factor):
        self._check_maps(factor.size)
        _coulomb_kernel(inputs.speed, inputs.normal_load, self._mu, dt, factor, inputs.segments)

    def static_friction(self, inputs, out):
        self._check_maps(out.size)
        fill_values(self._mu, out, inputs.segments)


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

    >>> from landlab_granularflow.rheology import LawInputs
    >>> from landlab_granularflow.solver.region import every_node
    >>> factor = np.empty(2)
    >>> inputs = LawInputs(every_node(2), speed=np.array([20.0, 0.1]),
    ...                    normal_load=np.full(2, 9.81), normal_thickness=np.full(2, 2.0))
    >>> law.friction_factor(inputs, 0.1, factor)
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
        self._mu = tangent(self._values["basal_friction_angle"])
        self._xi = self._values["voellmy_xi"]
        self._drag = self._values["gravity"] / self._xi

    def friction_factor(self, inputs, dt, factor):
        self._check_maps(factor.size)
        _voellmy_kernel(
            inputs.speed, inputs.normal_load, inputs.normal_thickness, dt, self._mu, self._drag,
            factor, inputs.segments,
        )  # fmt: skip

    def static_friction(self, inputs, out):
        self._check_maps(out.size)
        fill_values(self._mu, out, inputs.segments)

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


@nb.njit(**PARALLEL_JIT)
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


@nb.njit(forceinline=True, **JIT)
def _voellmy_speed(speed, load, thickness, dt, mu, drag):
    """New speed of a Voellmy step; ``drag = g / xi``."""
    excess = speed - dt * mu * load
    if excess <= 0.0 or thickness <= 0.0:
        return 0.0
    # U + a U^2 = excess, a = dt g / (xi h)
    a = dt * drag / thickness
    return 2.0 * excess / (1.0 + math.sqrt(1.0 + 4.0 * a * excess))


@nb.njit(**PARALLEL_JIT)
def _voellmy_kernel(speed, normal_load, thickness, dt, mu, drag, factor, segments):
    for k in nb.prange(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        for i in range(start, stop):
            new = _voellmy_speed(
                speed[i], normal_load[i], thickness[i], dt, value_at(mu, i), value_at(drag, i)
            )
            factor[i] = speed_ratio(new, speed[i])
