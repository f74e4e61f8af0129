"""Basal friction laws, applied as an implicit projection.

After the flux, gravity and pressure update of a stage, the predicted
momentum ``q*`` is scaled by a factor ``f`` in [0, 1] that a basal law
computes from the predicted 3-D speed ``|U*|``, the basal normal load per
unit thickness ``N`` and the step ``dt``. For Coulomb friction
``f = max(0, 1 - dt mu N / |U*|)`` (Mangeney-Castelnau et al. 2003): a cell
whose driving force is below ``mu N`` stops exactly and never reverses, and
no regularisation of ``u / |u|`` is needed.

A law is a small object with validated parameters and one method,
:meth:`BasalFriction.friction_factor`, on whole arrays.
"""

import numba as nb
import numpy as np

from ..solver.region import segment_bounds
from ._selectable import Selectable
from ._validate import angle_in_degrees


class BasalFriction(Selectable):
    """Interface of a basal friction law.

    A subclass declared with ``name="..."`` can be selected by that string.
    """

    registry = {}

    def friction_factor(self, speed, normal_load, thickness, dt, factor, segments):
        """Fill ``factor`` with the momentum scaling of the implicit friction step.

        Only the nodes of ``segments`` are needed (the other entries are
        never read).

        Parameters
        ----------
        speed : ndarray of float, shape (n_nodes,)
            Predicted 3-D speed ``|U*|`` without friction, m/s.
        normal_load : ndarray of float, shape (n_nodes,)
            Basal normal stress per unit density and vertical thickness
            ``sigma_n / (rho H)``, m/s^2.
        thickness : ndarray of float, shape (n_nodes,)
            Predicted bed-normal thickness, m.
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

    def parameters(self):
        """Dictionary of the law's parameters, for metadata."""
        return {}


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

    def __init__(self, *, basal_friction_angle=20.0):
        self._angle = angle_in_degrees(basal_friction_angle, "basal_friction_angle")
        self._mu = np.atleast_1d(np.tan(np.radians(self._angle)))

    @property
    def coefficient(self):
        """``mu = tan(delta)`` (scalar, or one value per node)."""
        return float(self._mu[0]) if self._mu.size == 1 else self._mu

    def friction_factor(self, speed, normal_load, thickness, dt, factor, segments):
        if self._mu.size not in (1, speed.size):
            raise ValueError(
                f"basal friction map has {self._mu.size} values for {speed.size} nodes"
            )
        _coulomb_kernel(speed, normal_load, self._mu, dt, factor, segments)

    def parameters(self):
        angle = self._angle
        return {"basal_friction_angle": float(angle) if angle.size == 1 else angle}


@nb.njit(parallel=True, cache=True, nogil=True)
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
