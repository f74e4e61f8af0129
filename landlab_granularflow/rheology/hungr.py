"""Hungr's strain-dependent earth pressure, carried with the material.

In Hungr's model (Hungr 1995, Can. Geotech. J. 32:610,
doi:10.1139/t95-063; the seed paper's Eqs. 3-5) the earth-pressure
coefficient is a history variable: compression ("loading") stiffens it
toward the passive value, extension ("unloading") softens it toward the
active value, each over a fixed strain,

    dK/dt (following the material) = S eps_c,
    S = (K_p - K_a) / 0.05 for eps_c > 0, (K_p - K_a) / 0.025 otherwise,

with the compressive strain rate ``eps_c = -du/dx`` for ``K_x`` and
``-dv/dy`` for ``K_y``, and ``K`` kept in ``[K_a, K_p]`` (the active and
passive values of Eq. 2a). Two corrections to the seed's text, after spec
section 4.3: the seed swaps the labels of ``K_a`` and ``K_p``, and its Eq.
(5) taken literally raises K under extension; here extension drives K
toward ``K_a``.

The solver carries K with the flow (an Eulerian tracer, first-order
upwind) and calls :meth:`Hungr.evolve` after each step. Axes are the grid's
(DAN3D aligns them with the motion).
"""

import numba as nb
import numpy as np

from ..solver.region import segment_bounds
from ..validate import positive
from .earth_pressure import FRICTION_ANGLES
from .earth_pressure import EarthPressure
from .earth_pressure import limit_coefficients
from .parameters import Parameter
from .parameters import scalar_or_map


class Hungr(EarthPressure, name="hungr"):
    """Strain-dependent earth pressure between the active and passive limits.

    Parameters
    ----------
    internal_friction_angle : float
        ``phi``, degrees, in [0, 90).
    basal_friction_angle : float or array_like of float
        ``delta``, degrees, ``delta <= phi`` (a node array gives maps of the
        limits).
    loading_strain : float, optional
        Compressive strain that takes K from ``K_a`` to ``K_p`` (Hungr: 5 %).
    unloading_strain : float, optional
        Extensional strain that takes K from ``K_p`` to ``K_a`` (Hungr: 2.5 %).

    Examples
    --------
    Material at rest (K = 1) compressed at 0.1 /s along x for 0.1 s, a
    strain of 1 %, stiffens by a fifth of ``K_p - K_a``; along y it is
    stretched by 1 % and softens by two fifths, down to the active limit:

    >>> import numpy as np
    >>> from landlab_granularflow.rheology import LawInputs
    >>> from landlab_granularflow.solver.region import every_node
    >>> law = Hungr(internal_friction_angle=30.0, basal_friction_angle=20.0)
    >>> k_a, k_p = law.active_coefficient, law.passive_coefficient
    >>> round(k_a, 4), round(k_p, 4)
    (0.6317, 2.7017)
    >>> gradients = np.zeros((4, 1))
    >>> gradients[0], gradients[3] = -0.1, 0.1
    >>> kx, ky = np.ones(1), np.ones(1)
    >>> law.evolve(LawInputs(every_node(1), gradients=gradients), 0.1, kx, ky)
    >>> round(float(kx[0]), 4), round(float(ky[0]), 4)
    (1.414, 0.6317)
    """

    # The stages need no gradients (K is carried); the solver computes them
    # for evolve after each step, the normal rates only.
    needs_velocity_gradients = False
    needs_shear_rates = False
    carries_history = True
    declared_parameters = (
        *FRICTION_ANGLES,
        Parameter("loading_strain", "1", 0.05, positive,
                  "Compressive strain from the active to the passive limit"),
        Parameter("unloading_strain", "1", 0.025, positive,
                  "Extensional strain from the passive to the active limit"),
    )  # fmt: skip

    def __init__(self, **values):
        super().__init__(**values)
        k = limit_coefficients(self._values)
        self._limits = np.atleast_2d(np.stack([k["kx_active"], k["kx_passive"]]).reshape(2, -1))
        self._loading = self._values["loading_strain"]
        self._unloading = self._values["unloading_strain"]

    @property
    def active_coefficient(self):
        """``K_a``, the lower limit (scalar or array)."""
        return scalar_or_map(self._limits[0])

    @property
    def passive_coefficient(self):
        """``K_p``, the upper limit (scalar or array)."""
        return scalar_or_map(self._limits[1])

    def coefficients(self, inputs, kx, ky):
        """Nothing to do: K is the carried state, see :meth:`evolve`."""

    def evolve(self, inputs, dt, kx, ky):
        _hungr_kernel(
            inputs.gradients, dt, self._limits, self._loading, self._unloading, kx, ky,
            inputs.segments,
        )  # fmt: skip

    def rest_range(self):
        """``K_a`` to ``K_p``, the limits of the carried coefficient."""
        return self._limits


@nb.njit(forceinline=True, cache=True)
def _strained(k, compression, dt, k_a, k_p, loading, unloading):
    """K after a compressive strain ``compression * dt``, kept in ``[k_a, k_p]``."""
    strain = loading if compression > 0.0 else unloading
    return min(max(k + (k_p - k_a) / strain * compression * dt, k_a), k_p)


@nb.njit(parallel=True, cache=True, nogil=True)
def _hungr_kernel(gradients, dt, limits, loading, unloading, kx, ky, segments):
    stride = 0 if limits.shape[1] == 1 else 1  # one parameter set, or one per node
    for k in nb.prange(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        for i in range(start, stop):
            j = i * stride
            k_a = limits[0, j]
            k_p = limits[1, j]
            kx[i] = _strained(kx[i], -gradients[0, i], dt, k_a, k_p, loading, unloading)
            ky[i] = _strained(ky[i], -gradients[3, i], dt, k_a, k_p, loading, unloading)
