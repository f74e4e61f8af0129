"""What the solver hands a rheology law: one object of named arrays.

Every law method takes a :class:`LawInputs` and reads the arrays it needs
by name, so a law never depends on the order of arguments, and a new law
that reads something new adds a field here instead of a second call
signature. The solver fills the fields that cost nothing (views of its own
state); what costs a pass over the region (the velocity gradients) it
computes only for a closure that declares it needs them
(``EarthPressure.needs_velocity_gradients``).
"""

from dataclasses import dataclass

import numpy as np


@dataclass(slots=True)
class LawInputs:
    """Named per-node arrays of one stage, all of shape ``(n_nodes,)`` unless stated.

    Only the nodes of ``segments`` are meaningful; a field a method does not
    use may be None.

    Attributes
    ----------
    segments : ndarray of int, shape (n_segments, 2)
        ``(start, stop)`` node ranges to fill (the solver's active region;
        :func:`~landlab_granularflow.solver.region.every_node` covers a
        whole array).
    thickness : ndarray of float, optional
        The state's thickness ``H``, m: vertical on a DEM, bed-normal on a
        reference plane.
    cosine : ndarray of float, optional
        Cosine of the bed slope (the bed-normal thickness is ``c H``; 1 on
        a reference plane).
    pressure_gravity : ndarray of float, optional
        ``g_p`` with the basal pressure ``p_zz = rho g_p H``, m/s^2: ``g
        c^2`` on a DEM, ``g cos(theta)`` on a reference plane.
    gradients : ndarray of float, shape (4, n_nodes), optional
        ``du/dx, du/dy, dv/dx, dv/dy`` at nodes, 1/s (zero at dry nodes),
        for closures that need them.
    speed : ndarray of float, optional
        Predicted 3-D speed ``|U*|`` of the stage without friction, m/s.
    normal_load : ndarray of float, optional
        Basal normal load ``N = sigma_n / (rho h)``, m/s^2: the bed-normal
        gravity, with the centripetal term where enabled.
    normal_thickness : ndarray of float, optional
        Predicted bed-normal thickness ``h``, m.

    Examples
    --------
    >>> from landlab_granularflow.solver.region import every_node
    >>> inputs = LawInputs(every_node(3), thickness=np.ones(3))
    >>> inputs.segments.tolist(), inputs.gradients is None
    ([[0, 3]], True)
    """

    segments: np.ndarray
    thickness: np.ndarray | None = None
    cosine: np.ndarray | None = None
    pressure_gravity: np.ndarray | None = None
    gradients: np.ndarray | None = None
    speed: np.ndarray | None = None
    normal_load: np.ndarray | None = None
    normal_thickness: np.ndarray | None = None
