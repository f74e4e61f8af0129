"""Lateral stress closures: the earth-pressure coefficients ``K_x, K_y``.

``K = p_xx / p_zz`` is the ratio of a bed-parallel normal stress to the
bed-normal one. The depth-integrated lateral pressure is ``1/2 K g_n h^2``.

A closure is a small object with declared parameters (see
:mod:`~landlab_granularflow.rheology.parameters`) and one method,
:meth:`EarthPressure.coefficients`, that fills whole arrays of ``K_x`` and
``K_y`` from the velocity gradients. The solver takes the object and never
asks for its name, so a new closure is a new subclass and nothing else.
"""

import numba as nb
import numpy as np

from ..solver.region import fill_segments
from ..solver.region import segment_bounds
from ..validate import positive
from ._selectable import Selectable
from ._tanh import tanh
from .parameters import BASAL_FRICTION_ANGLE
from .parameters import INTERNAL_FRICTION_ANGLE
from .parameters import DeclaredParameters
from .parameters import Parameter
from .parameters import one_of
from .parameters import optional
from .parameters import scalar_or_map


class EarthPressure(Selectable, DeclaredParameters):
    """Interface of a lateral stress closure.

    A subclass declared with ``name="..."`` can be selected by that string;
    its ``declared_parameters`` give its constructor and :meth:`parameters`
    (:class:`~landlab_granularflow.rheology.parameters.DeclaredParameters`).

    Attributes
    ----------
    needs_velocity_gradients : bool
        If True the solver computes the velocity gradients every stage and
        passes them to :meth:`coefficients` (``inputs.gradients``; None
        otherwise). Every other input is always there.
    needs_shear_rates : bool
        If False the closure reads only the normal strain rates ``du/dx``
        and ``dv/dy`` of the gradients (rows 0 and 3), and the solver leaves
        rows 1 and 2 unfilled.
    carries_history : bool
        If True the coefficients are a property of the material, not of the
        current strain rate: the solver keeps ``kx`` and ``ky`` from step
        to step (1 where material arrives), carries them with the flow, and
        after each step calls :meth:`evolve`; :meth:`coefficients` is then
        not needed.
    """

    needs_velocity_gradients = False
    needs_shear_rates = True
    carries_history = False
    registry = {}

    def coefficients(self, inputs, kx, ky):
        """Fill ``kx`` and ``ky`` (arrays of shape ``(n_nodes,)``).

        Only the nodes of ``inputs.segments`` are needed; the other entries
        must stay finite (they are read, and multiplied by zero thickness).

        Parameters
        ----------
        inputs : LawInputs
            The stage's arrays (:class:`~landlab_granularflow.solver.law_inputs.LawInputs`):
            ``gradients`` (``du/dx, du/dy, dv/dx, dv/dy`` at nodes, 1/s,
            where :attr:`needs_velocity_gradients`), the thickness ``H`` and
            ``pressure_gravity`` (the basal pressure is ``rho g_p H``).
        kx, ky : ndarray of float, shape (n_nodes,)
            Output earth-pressure coefficients.
        """
        raise NotImplementedError

    def evolve(self, inputs, dt, kx, ky):
        """Update carried coefficients for the strain of one step (``carries_history``).

        Parameters
        ----------
        inputs : LawInputs
            The arrays at the end of the step, with its velocity
            ``gradients`` (1/s).
        dt : float
            Step, s.
        kx, ky : ndarray of float, shape (n_nodes,)
            The carried coefficients, already moved with the flow; updated
            in place at the nodes of ``inputs.segments``.
        """
        raise NotImplementedError

    def rest_range(self):
        """The earth-pressure coefficients a mass at rest may take.

        A granular mass at rest can carry any lateral stress between the
        limits of its yield criterion (the active and passive limits of a
        Mohr-Coulomb material): the solver keeps material at rest wherever
        some coefficient in this range balances it (see
        :func:`~landlab_granularflow.solver._kernels.mark_static`).

        Returns
        -------
        ndarray of float, shape (2, m), or None
            Lower and upper limit, one value (``m = 1``) or one per node;
            None (the default) if material at rest takes the coefficients
            the closure gives it.
        """
        return None


class Hydraulic(EarthPressure, name="hydraulic"):
    """Hydrostatic lateral stress, ``K_x = K_y = 1`` (shallow-water model).

    Examples
    --------
    >>> import numpy as np
    >>> from landlab_granularflow.rheology import LawInputs
    >>> from landlab_granularflow.solver.region import every_node
    >>> kx, ky = np.zeros(3), np.zeros(3)
    >>> Hydraulic().coefficients(LawInputs(every_node(3)), kx, ky)
    >>> kx, ky
    (array([1., 1., 1.]), array([1., 1., 1.]))
    """

    def coefficients(self, inputs, kx, ky):
        fill_segments(kx, 1.0, inputs.segments)
        fill_segments(ky, 1.0, inputs.segments)

    def rest_range(self):
        """``K = 1`` at rest as in motion."""
        return np.ones((2, 1))


#: The declared friction angles of a Mohr-Coulomb closure, ``phi`` and ``delta``.
FRICTION_ANGLES = (INTERNAL_FRICTION_ANGLE, BASAL_FRICTION_ANGLE)


def limit_coefficients(values):
    """:func:`savage_hutter_coefficients` of a Mohr-Coulomb closure's friction angles.

    ``values`` holds the closure's checked ``internal_friction_angle`` and
    ``basal_friction_angle`` (see :data:`FRICTION_ANGLES`); ``delta`` must
    not exceed ``phi`` at any node, as the active and passive coefficients
    are real only then.

    Examples
    --------
    >>> k = limit_coefficients({"internal_friction_angle": 30.0,
    ...                         "basal_friction_angle": np.array([10.0, 20.0])})
    >>> np.round(k["kx_active"], 4)
    array([0.397 , 0.6317])
    >>> limit_coefficients({"internal_friction_angle": 20.0, "basal_friction_angle": 25.0})
    Traceback (most recent call last):
    ...
    ValueError: basal_friction_angle (25.0 degrees) must not exceed ...
    """
    phi, delta = values["internal_friction_angle"], values["basal_friction_angle"]
    if np.any(delta > phi):
        raise ValueError(
            f"basal_friction_angle ({float(np.max(delta))} degrees) must not exceed "
            f"internal_friction_angle ({float(phi)} degrees): the earth-pressure "
            "coefficients are not real for delta > phi"
        )
    return savage_hutter_coefficients(phi, delta)


def savage_hutter_coefficients(internal_friction_angle, basal_friction_angle):
    """Active and passive earth-pressure coefficients of Savage & Hutter.

    Eq. (2a, 2b) of the seed paper (Savage & Hutter 1989; Hutter et al.
    1993)::

        K_x = 2 sec^2(phi) [1 -/+ sqrt(1 - cos^2(phi) / cos^2(delta))] - 1
        K_y(K_x) = 1/2 [K_x + 1 -/+ sqrt((K_x - 1)^2 + 4 tan^2(delta))]

    upper signs active (extension), lower passive (compression).

    Parameters
    ----------
    internal_friction_angle, basal_friction_angle : float or ndarray
        ``phi`` and ``delta`` in degrees, ``delta <= phi``.

    Returns
    -------
    dict of ndarray
        ``kx_active``, ``kx_passive`` and the four ``K_y`` branches
        ``ky_active_of_kx_active``, ``ky_passive_of_kx_active``,
        ``ky_active_of_kx_passive``, ``ky_passive_of_kx_passive``.

    Examples
    --------
    Rankine's values for ``delta = 0``:

    >>> k = savage_hutter_coefficients(30.0, 0.0)
    >>> round(float(k["kx_active"]), 4), round(float(k["kx_passive"]), 4)
    (0.3333, 3.0)
    """
    phi = np.radians(internal_friction_angle)
    delta = np.radians(basal_friction_angle)
    root = np.sqrt(np.maximum(1.0 - np.cos(phi) ** 2 / np.cos(delta) ** 2, 0.0))
    sec2 = 1.0 / np.cos(phi) ** 2
    kx_act = 2.0 * sec2 * (1.0 - root) - 1.0
    kx_pas = 2.0 * sec2 * (1.0 + root) - 1.0

    def ky(kx, sign):
        return 0.5 * (kx + 1.0 + sign * np.sqrt((kx - 1.0) ** 2 + 4.0 * np.tan(delta) ** 2))

    return {
        "kx_active": kx_act,
        "kx_passive": kx_pas,
        "ky_active_of_kx_active": ky(kx_act, -1.0),
        "ky_passive_of_kx_active": ky(kx_act, 1.0),
        "ky_active_of_kx_passive": ky(kx_pas, -1.0),
        "ky_passive_of_kx_passive": ky(kx_pas, 1.0),
    }


class SavageHutter(EarthPressure, name="savage_hutter"):
    """Savage-Hutter active/passive earth pressure.

    ``K`` is active where the material extends and passive where it is
    compressed. The switch is regularised,
    ``t = tanh(rate / strain_rate_scale)``, with ``K = K_rest - t (K_rest -
    K_act)`` for ``t > 0`` and ``K = K_rest - t (K_pas - K_rest)`` for
    ``t < 0``, so ``K`` passes continuously through ``K_rest`` at rest.

    Parameters
    ----------
    internal_friction_angle : float
        ``phi``, degrees, in [0, 90).
    basal_friction_angle : float or array_like of float
        ``delta``, degrees, ``delta <= phi`` (a node array gives a map of K).
    switch : {"divergence", "componentwise"}, optional
        ``"divergence"`` (Iverson & Denlinger 2001; Titan2D): one ``K_x``
        branch for both directions, chosen by the sign of ``du/dx + dv/dy``;
        independent of the grid's orientation, hence the default.
        ``"componentwise"`` (Savage & Hutter 1991; Gray et al. 1999): ``K_x``
        by the sign of ``du/dx`` and ``K_y`` from Eq. (2b) by the sign of
        ``dv/dy``; depends on the grid axes.
    strain_rate_scale : float, optional
        Width of the regularised switch, 1/s. The default, 1e-4 1/s, is
        several hundred times below the strain rates of field flows (0.06
        1/s for 30 m/s over 1 km) and of the spreading parabolic cap (0.1
        1/s). A wider switch gives intermediate ``K`` to the nearly rigid
        rear of a sliding mass, whose numerical strain rate is of order
        1e-3 1/s: with 1e-3 the cap of Savage & Hutter (1989) was 1 % too
        low at dx = 0.1 m and 3 % at dx = 0.05 m (it did not converge);
        with 1e-4 it converges at first order, as with a constant ``K``
        (``tests/verification/test_similarity.py``).
    rest_coefficient : float, optional
        ``K_rest``; default the mean of the active and passive ``K_x``.

    Examples
    --------
    >>> import numpy as np
    >>> from landlab_granularflow.rheology import LawInputs
    >>> from landlab_granularflow.solver.region import every_node
    >>> sh = SavageHutter(internal_friction_angle=35.0, basal_friction_angle=25.0)
    >>> gradients = np.zeros((4, 2))
    >>> gradients[0] = [1.0, -1.0]   # du/dx: extension, compression
    >>> kx, ky = np.empty(2), np.empty(2)
    >>> sh.coefficients(LawInputs(every_node(2), gradients=gradients), kx, ky)
    >>> np.round(kx, 4)
    array([0.7052, 3.2559])
    >>> SavageHutter(internal_friction_angle=20.0, basal_friction_angle=25.0)
    Traceback (most recent call last):
    ...
    ValueError: basal_friction_angle (25.0 degrees) must not exceed ...
    """

    needs_velocity_gradients = True
    needs_shear_rates = False
    _SWITCHES = {"divergence": 0, "componentwise": 1}
    declared_parameters = (
        *FRICTION_ANGLES,
        Parameter("switch", None, "divergence", one_of(*_SWITCHES),
                  "Active/passive switch"),
        Parameter("strain_rate_scale", "s-1", 1e-4, positive,
                  "Width of the regularised switch"),
        Parameter("rest_coefficient", "1", None, optional(positive),
                  "Earth-pressure coefficient at rest"),
    )  # fmt: skip

    def __init__(self, **values):
        super().__init__(**values)
        self._rate = self._values["strain_rate_scale"]
        k = limit_coefficients(self._values)
        self._table = np.atleast_2d(
            np.stack(
                [
                    k["kx_active"],
                    k["kx_passive"],
                    k["ky_active_of_kx_active"],
                    k["ky_passive_of_kx_active"],
                    k["ky_active_of_kx_passive"],
                    k["ky_passive_of_kx_passive"],
                ]
            ).reshape(6, -1)
        )
        rest = self._values["rest_coefficient"]
        if rest is None:
            self._rest = 0.5 * (self._table[0] + self._table[1])
        else:
            self._rest = np.full(self._table.shape[1], rest)

    @property
    def active_coefficient(self):
        """``K_x`` in extension (scalar or array)."""
        return scalar_or_map(self._table[0])

    @property
    def passive_coefficient(self):
        """``K_x`` in compression (scalar or array)."""
        return scalar_or_map(self._table[1])

    def coefficients(self, inputs, kx, ky):
        _savage_hutter_kernel(
            inputs.gradients,
            self._table,
            self._rest,
            self._rate,
            self._SWITCHES[self._values["switch"]],
            kx,
            ky,
            inputs.segments,
        )

    def rest_range(self):
        """``K_act`` to ``K_pas``: a mass at rest is neither extended nor compressed."""
        return self._table[:2]


@nb.njit(forceinline=True, cache=True)
def _blend(t, rest, active, passive):
    """``K`` a fraction ``|t|`` of the way from ``rest`` to ``active`` (t > 0) or
    ``passive`` (t < 0); a select, not a branch, so that the kernel vectorises."""
    return rest - t * ((rest - active) if t >= 0.0 else (passive - rest))


@nb.njit(forceinline=True, cache=True)
def _switch(strain_rate, scale):
    """The regularised switch ``tanh(strain_rate / scale)`` (see :mod:`._tanh`)."""
    return tanh(strain_rate / scale)


@nb.njit(parallel=True, cache=True, nogil=True)
def _savage_hutter_kernel(gradients, table, rest, rate, componentwise, kx, ky, segments):
    # One parameter set, or one per node (a map of delta). The loops differ
    # only in the parameter index; the first keeps it constant, so that the
    # coefficients are loaded once instead of once per node.
    one_set = table.shape[1] == 1
    for k in nb.prange(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        if one_set:
            for i in range(start, stop):
                _savage_hutter_node(gradients, table, rest, rate, componentwise, kx, ky, i, 0)
        else:
            for i in range(start, stop):
                _savage_hutter_node(gradients, table, rest, rate, componentwise, kx, ky, i, i)


@nb.njit(inline="always", cache=True)
def _savage_hutter_node(gradients, table, rest, rate, componentwise, kx, ky, i, j):
    """K at node ``i`` from the parameter set ``j``."""
    if componentwise:
        tx = _switch(gradients[0, i], rate)
        k_x = _blend(tx, rest[j], table[0, j], table[1, j])
        # The K_y branches follow the K_x actually chosen (AvaFrame's four
        # combinations), interpolated in the same way as K_x.
        wx = 0.5 * (1.0 - tx)
        ky_act = (1.0 - wx) * table[2, j] + wx * table[4, j]
        ky_pas = (1.0 - wx) * table[3, j] + wx * table[5, j]
        ty = _switch(gradients[3, i], rate)
        kx[i] = k_x
        ky[i] = _blend(ty, 0.5 * (ky_act + ky_pas), ky_act, ky_pas)
    else:
        t = _switch(gradients[0, i] + gradients[3, i], rate)
        k = _blend(t, rest[j], table[0, j], table[1, j])
        kx[i] = k
        ky[i] = k
