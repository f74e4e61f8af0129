"""The seed paper's constitutive model: earth pressure from the mu(I) law.

Fei et al. (2015) take the normal stresses of a depth-averaged flow from
the mu(I) law of Jop, Forterre & Pouliquen (2006, Nature 441:727,
doi:10.1038/nature04801) instead of the Savage-Hutter active/passive rule.
The model below is this package's reconstruction of theirs (the paper's
own text beyond its section 3.1 was not available). With the bed-normal shear
neglected (the seed's section 3.1 assumption), incompressibility and
``p_ii = P - 2 eta du_i/dx_i``, ``eta = mu(I) P / |gamma|``, the pressure
``P`` cancels from the ratios ``K = p_xx / p_zz``::

    K_x = [1 - 2 mu a / |gamma|] / [1 + 2 mu (a + c) / |gamma|]
    K_y = [1 - 2 mu c / |gamma|] / [1 + 2 mu (a + c) / |gamma|]
    |gamma|^2 = 2 [a^2 + c^2 + (a + c)^2] + s^2 + gamma_eps^2

with ``a = du/dx``, ``c = dv/dy``, ``s = du/dy + dv/dx`` and the friction
coefficient of the law::

    mu(I) = mu_s + (mu_2 - mu_s) / (I_0 / I + 1),   I = |gamma| d / sqrt(P / rho_s)

In one dimension ``K = (1 -/+ mu) / (1 +/- mu)``: Rankine's coefficients with
``sin(phi)`` replaced by ``mu``. Both ratios stay positive for every
strain-rate direction if and only if ``mu < sqrt(3)/2``.
"""

import math

import numba as nb
import numpy as np

from ..solver.region import segment_bounds
from ..validate import positive
from .earth_pressure import EarthPressure
from .parameters import Parameter
from .parameters import count
from .parameters import single_fraction

#: Largest friction coefficient that keeps ``p_xx``, ``p_yy`` and ``p_zz``
#: positive for all strain rates: ``|a| / |gamma|`` and ``|a + c| / |gamma|``
#: reach ``1/sqrt(3)``, so ``2 mu / sqrt(3) < 1`` is needed.
POSITIVITY_BOUND = math.sqrt(3.0) / 2.0


def mu_i_coefficient_range(friction_coefficient):
    """Range of the earth-pressure coefficient of the mu(I) model at a given ``mu``.

    In one dimension (``c = s = 0``) the model has two values, extension
    and compression::

        K_active = (1 - mu) / (1 + mu),   K_passive = 1 / K_active

    In two dimensions ``K_x`` is continuous in the strain-rate direction.
    Shear ``s`` only brings ``K`` nearer to 1, so the extremes lie at
    ``s = 0``, where ``K_x = k`` is a line in the plane of ``(a, c) /
    |gamma|`` tangent to the ellipse ``4 (x^2 + x y + y^2) = 1``. Tangency
    gives ``(1 - k)^2 = m (1 + k + k^2)`` with ``m = 4 mu^2 / 3``::

        K_min = [2 + m - sqrt(3 m (4 - m))] / [2 (1 - m)],   K_max = 1 / K_min

    ``K_y`` has the same range (exchange ``a`` and ``c``).

    Parameters
    ----------
    friction_coefficient : float or array_like of float
        ``mu``, in [0, sqrt(3)/2).

    Returns
    -------
    dict of ndarray
        ``kx_active`` and ``kx_passive`` (1-D values), ``kx_min`` and
        ``kx_max`` (bounds over all 2-D strain rates).

    Examples
    --------
    ``mu = 0.5`` gives Rankine's 1/3 and 3 (Savage-Hutter with ``phi = 30``,
    ``delta = 0``); in two dimensions the range is wider:

    >>> k = mu_i_coefficient_range(0.5)
    >>> [round(float(k[key]), 4) for key in ("kx_active", "kx_passive", "kx_min", "kx_max")]
    [0.3333, 3.0, 0.3139, 3.1861]
    """
    mu = _friction_coefficient(friction_coefficient, "friction_coefficient")
    active = (1.0 - mu) / (1.0 + mu)
    m = 4.0 * mu**2 / 3.0
    k_min = (2.0 + m - np.sqrt(3.0 * m * (4.0 - m))) / (2.0 * (1.0 - m))
    return {"kx_active": active, "kx_passive": 1.0 / active, "kx_min": k_min, "kx_max": 1.0 / k_min}


def _friction_coefficient(value, name):
    """``value`` as a float array, checked to lie in ``[0, POSITIVITY_BOUND)``."""
    mu = np.asarray(value, dtype=float)
    if mu.size == 0 or not np.all(np.isfinite(mu)) or np.any(mu < 0.0):
        raise ValueError(f"{name} must be a non-negative number (got {value!r})")
    if np.any(mu >= POSITIVITY_BOUND):
        raise ValueError(
            f"{name} must be below sqrt(3)/2 = {POSITIVITY_BOUND:.4f} (got {value!r}): "
            "a larger friction coefficient makes the normal stresses of the mu(I) "
            "model negative for some strain-rate directions"
        )
    return mu


def _single_friction(value, name):
    """One friction coefficient in ``[0, POSITIVITY_BOUND)``, as a float."""
    mu = _friction_coefficient(value, name)
    if mu.ndim:
        raise ValueError(f"{name} must be a single number")
    return float(mu)


class MuI(EarthPressure, name="mu_i"):
    """Earth-pressure coefficients from the mu(I) law (the seed paper's model).

    ``K_x`` and ``K_y`` follow from the in-plane velocity gradients by the
    formulas of :mod:`this module <landlab_granularflow.rheology.mu_i>`
    ``K`` passes continuously through 1 at rest: the
    regularisation ``gamma_eps`` is the strain rate over which ``K`` moves
    from 1 to its limit, the role of the stiffness of Hungr's law.

    The inertial number needs the mean pressure ``P``. Its depth average
    is ``P = p_zz / (1 + 2 mu (a + c) / |gamma|)`` with the depth-averaged
    ``p_zz = 1/2 rho g_n h``; ``P`` depends on ``mu``, so it is found by
    fixed-point iterations from ``P = p_zz``. Given ``thickness`` and
    ``pressure_gravity``, :meth:`coefficients` evaluates ``mu(I)`` node by
    node. The solver passes neither today: then ``P`` is taken as infinite,
    ``I = 0`` and ``mu = mu_s``, the quasi-static limit. In-plane strain
    rates keep ``I`` far below ``I_0`` (``I = 2e-5`` in a 10 m thick flow
    extending at ``du/dx = 0.1`` 1/s), so ``mu_s`` is then accurate to 1e-4
    at field scale; in the 2 cm laboratory layer of the examples below,
    ``mu(I)`` is 2.5 % above ``mu_s``.

    Parameters
    ----------
    mu_s : float, optional
        Static friction coefficient, in [0, sqrt(3)/2). Default ``tan(20.9
        deg)``, glass beads (Jop et al. 2005, JFM 541:167).
    mu_2 : float, optional
        Friction coefficient at large ``I``, in ``[mu_s, sqrt(3)/2)``;
        ``mu_2 = mu_s`` gives a constant ``mu``. Default ``tan(32.76 deg)``.
    inertial_number_ref : float, optional
        ``I_0``, > 0. Default 0.279.
    grain_diameter : float, optional
        ``d``, m. Default 0.5 mm.
    solid_fraction : float, optional
        ``phi_s = rho / rho_s``, in (0, 1]. Default 0.6. The solver's
        pressures are per unit bulk density ``rho``, so ``P / rho_s = phi_s
        (P / rho)``: the grain density enters ``I`` only through ``phi_s``.
    strain_rate_eps : float, optional
        ``gamma_eps``, 1/s, > 0. In one dimension the regularisation
        replaces ``mu`` by ``mu / sqrt(1 + (gamma_eps / |gamma|)^2)``, within
        0.5 % of ``mu`` where ``|gamma| > 10 gamma_eps``. The default 1e-3
        is at least 30 times below the in-plane rates of field flows
        (``|gamma| = 2 du/dx``: 0.06 1/s for 30 m/s over 1 km, 0.1-0.2 1/s
        for the spreading parabolic cap) and far below those of laboratory
        chutes (1-10 1/s), so it works at both scales; near-rigid parts of a
        flow get ``K`` near 1.
    pressure_iterations : int, optional
        Fixed-point iterations for the mean pressure, >= 0; 0 takes
        ``P = p_zz``. Two converge ``mu`` to 1e-7.

    Examples
    --------
    Extension, compression and rest along x (``mu = mu_s``, no thickness):

    >>> import numpy as np
    >>> from landlab_granularflow.rheology import LawInputs
    >>> from landlab_granularflow.solver.region import every_node
    >>> gradients = np.zeros((4, 3))
    >>> gradients[0] = [2.0, -2.0, 0.0]   # du/dx, 1/s
    >>> kx, ky = np.empty(3), np.empty(3)
    >>> MuI().coefficients(LawInputs(every_node(3), gradients=gradients), kx, ky)
    >>> np.round(kx, 4)
    array([0.4473, 2.2355, 1.    ])

    A 2 cm layer of glass beads on a 30 degree slope is rate-dependent:

    >>> thickness = np.full(3, 0.02)
    >>> pressure_gravity = np.full(3, 9.81 * np.cos(np.radians(30.0)))
    >>> inputs = LawInputs(every_node(3), thickness=thickness,
    ...                    pressure_gravity=pressure_gravity, gradients=gradients)
    >>> MuI().coefficients(inputs, kx, ky)
    >>> np.round(kx, 4)
    array([0.4375, 2.2691, 1.    ])
    >>> MuI(mu_2=0.9)
    Traceback (most recent call last):
    ...
    ValueError: mu_2 must be below sqrt(3)/2 = 0.8660 (got 0.9): ...
    """

    needs_velocity_gradients = True
    declared_parameters = (
        Parameter("mu_s", "1", 0.381863, _single_friction,
                  "Static friction coefficient"),
        Parameter("mu_2", "1", 0.643468, _single_friction,
                  "Friction coefficient at large inertial numbers"),
        Parameter("inertial_number_ref", "1", 0.279, positive, "Inertial number scale I_0"),
        Parameter("grain_diameter", "m", 0.5e-3, positive, "Grain diameter"),
        Parameter("solid_fraction", "1", 0.6, single_fraction, "Solid volume fraction"),
        Parameter("strain_rate_eps", "s-1", 1e-3, positive,
                  "Regularisation strain rate gamma_eps"),
        Parameter("pressure_iterations", None, 2, count,
                  "Fixed-point iterations for the mean pressure"),
    )  # fmt: skip

    def __init__(self, **values):
        super().__init__(**values)
        self._mu_s = self._values["mu_s"]
        self._mu_2 = self._values["mu_2"]
        if self._mu_2 < self._mu_s:
            raise ValueError(
                f"mu_2 ({self._mu_2}) must not be below mu_s ({self._mu_s}): mu(I) "
                "grows with the inertial number"
            )
        self._i0 = self._values["inertial_number_ref"]
        self._diameter = self._values["grain_diameter"]
        self._fraction = self._values["solid_fraction"]
        self._eps = self._values["strain_rate_eps"]
        self._iterations = self._values["pressure_iterations"]
        # What the kernel reads without a thickness: one infinitely thick
        # node, the quasi-static limit I = 0.
        self._quasi_static = (np.array([np.inf]), np.ones(1))

    def coefficients(self, inputs, kx, ky):
        """Fill ``kx`` and ``ky`` at the nodes of ``inputs.segments``.

        Reads ``inputs.gradients``, and ``inputs.thickness`` with
        ``inputs.pressure_gravity`` (see :meth:`friction`); without a
        thickness ``mu = mu_s``.
        """
        _mu_i_kernel(
            inputs.gradients, *self._law(inputs.thickness, inputs.pressure_gravity), kx, ky,
            inputs.segments,
        )  # fmt: skip

    def friction(self, gradients, thickness, pressure_gravity):
        """Inertial number and friction coefficient at every node.

        Parameters
        ----------
        gradients : ndarray of float, shape (4, n_nodes)
            ``du/dx, du/dy, dv/dx, dv/dy`` at nodes, 1/s.
        thickness : ndarray of float, shape (n_nodes,), optional
            The state's thickness ``H`` (vertical on a DEM, bed-normal on a
            reference plane), m. Without it ``mu = mu_s``.
        pressure_gravity : ndarray of float, shape (n_nodes,), optional
            ``g_p`` with ``p_zz = rho g_p H`` at the base, m/s^2: ``g c^2``
            on a DEM (``c`` the cosine of the bed slope), ``g cos(theta)``
            on a reference plane. Needed with ``thickness``.

        Returns
        -------
        inertial_number, friction_coefficient : ndarray of float, shape (n_nodes,)
            ``I`` (infinite where the thickness is 0) and ``mu(I)``.

        Examples
        --------
        For example, a 2 cm layer on a 30 degree slope,
        ``du/dx = 2`` 1/s, mean pressure ``p_zz`` (no iteration):

        >>> import numpy as np
        >>> gradients = np.array([[2.0], [0.0], [0.0], [0.0]])
        >>> i, mu = MuI(pressure_iterations=0).friction(
        ...     gradients, np.array([0.02]), np.array([9.81 * np.cos(np.radians(30.0))]))
        >>> round(float(i[0]), 4), round(float(mu[0]), 4)
        (0.0089, 0.3899)
        """
        ratio = np.empty(gradients.shape[1])
        mu = np.empty_like(ratio)
        _friction_kernel(gradients, *self._law(thickness, pressure_gravity), ratio, mu)
        with np.errstate(divide="ignore"):
            return self._i0 / ratio, mu

    def _law(self, thickness, pressure_gravity):
        """Kernel arguments before the outputs: the pressure fields and the law."""
        if thickness is None:
            thickness, pressure_gravity = self._quasi_static
            stride, iterations = 0, 0
        else:
            stride, iterations = 1, self._iterations
        return (
            thickness,
            pressure_gravity,
            stride,
            self._mu_s,
            self._mu_2 - self._mu_s,
            self._eps**2,
            0.5 * self._fraction,
            self._i0 / self._diameter,
            iterations,
        )

    def rest_range(self):
        """The model's range of ``K`` at ``mu = mu_s`` (see :func:`mu_i_coefficient_range`)."""
        k = mu_i_coefficient_range(self._mu_s)
        return np.array([[float(k["kx_min"])], [float(k["kx_max"])]])


@nb.njit(parallel=True, cache=True, nogil=True)
def _mu_i_kernel(
    gradients, thickness, pressure_gravity, stride, mu_s, d_mu, eps2, stress_factor,
    ratio_factor, iterations, kx, ky, segments,
):  # fmt: skip
    for k in nb.prange(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        for i in range(start, stop):
            _, _, kx[i], ky[i] = _mu_i_node(
                gradients, thickness, pressure_gravity, i, i * stride, mu_s, d_mu, eps2,
                stress_factor, ratio_factor, iterations,
            )  # fmt: skip


@nb.njit(cache=True, nogil=True)
def _friction_kernel(
    gradients, thickness, pressure_gravity, stride, mu_s, d_mu, eps2, stress_factor,
    ratio_factor, iterations, ratio, mu,
):  # fmt: skip
    for i in range(ratio.size):
        ratio[i], mu[i], _, _ = _mu_i_node(
            gradients, thickness, pressure_gravity, i, i * stride, mu_s, d_mu, eps2,
            stress_factor, ratio_factor, iterations,
        )  # fmt: skip


@nb.njit(inline="always", cache=True)
def _mu_i_node(
    gradients, thickness, pressure_gravity, i, j, mu_s, d_mu, eps2, stress_factor,
    ratio_factor, iterations,
):  # fmt: skip
    """``I_0 / I``, ``mu``, ``K_x`` and ``K_y`` at node ``i``, pressure of node ``j``.

    ``stress_factor`` is ``phi_s / 2``, so that ``p_zz / rho_s`` at
    mid-depth is ``stress_factor g_p H``; ``ratio_factor`` is ``I_0 / d``. The ratio
    ``I_0 / I`` rather than ``I`` keeps every division finite (``|gamma| >=
    gamma_eps > 0``) for dry (``I_0 / I = 0``) and quasi-static
    (``I_0 / I = inf``) nodes alike.
    """
    # Double precision whatever the storage.
    a = np.float64(gradients[0, i])
    c = np.float64(gradients[3, i])
    s = np.float64(gradients[1, i]) + np.float64(gradients[2, i])
    rate = math.sqrt(2.0 * (a * a + c * c + (a + c) * (a + c)) + s * s + eps2)
    dilation = (a + c) / rate
    stress_zz = stress_factor * np.float64(pressure_gravity[j]) * np.float64(thickness[j])
    ratio = ratio_factor * math.sqrt(stress_zz) / rate
    mu = mu_s + d_mu / (1.0 + ratio)
    for _ in range(iterations):
        ratio = ratio_factor * math.sqrt(stress_zz / (1.0 + 2.0 * mu * dilation)) / rate
        mu = mu_s + d_mu / (1.0 + ratio)
    normal = 1.0 + 2.0 * mu * dilation
    return ratio, mu, (1.0 - 2.0 * mu * a / rate) / normal, (1.0 - 2.0 * mu * c / rate) / normal
