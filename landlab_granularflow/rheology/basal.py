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
:meth:`BasalFriction.friction_factor`, on whole arrays. This module holds
the interface and the checks the laws share; the laws are in
:mod:`.coulomb` (Coulomb and Voellmy), :mod:`.pouliquen_forterre` and
:mod:`.mu_i_friction`, their shared per-node arithmetic in
:mod:`.basal_kernels`. Each numeric parameter of these laws is a scalar or
an array of one value per node (a map).
"""

import numpy as np

from ._selectable import Selectable
from .parameters import DeclaredParameters
from .parameters import check_map_sizes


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

    def friction_factor(self, inputs, dt, factor):
        """Fill ``factor`` with the momentum scaling of the implicit friction step.

        Only the nodes of ``inputs.segments`` are needed (the other entries
        are never read).

        Parameters
        ----------
        inputs : LawInputs
            The stage's arrays (:class:`~landlab_granularflow.solver.law_inputs.LawInputs`).
            A law reads ``speed``, the predicted 3-D speed ``|U*|`` without
            friction (m/s); ``normal_load``, ``N = sigma_n / (rho h)``, the
            bed-normal gravity with the centripetal term where enabled (m/s^2;
            ``rho H N`` is the normal force per unit horizontal area, ``H``
            the vertical thickness); and ``normal_thickness``, the predicted
            bed-normal thickness ``h`` (m).
        dt : float
            Step, s.
        factor : ndarray of float, shape (n_nodes,)
            Output factor in [0, 1]; 0 where the speed is 0.
        """
        raise NotImplementedError

    def static_friction(self, inputs, out):
        """Fill ``out`` with the friction coefficient of material at rest.

        The ratio ``mu_0`` of the basal shear stress the bed can hold to the
        normal stress, for material that does not move: a layer at rest
        starts to move (a face between cells at rest yields) only where the
        driving stress exceeds ``mu_0`` times the normal stress. It is the
        limit of the law's ``tau_b / sigma_n`` as the speed goes to zero.

        Parameters
        ----------
        inputs : LawInputs
            The stage's arrays; a law may read ``thickness`` (vertical ``H``,
            m) and ``cosine`` (of the bed slope: the bed-normal thickness is
            ``c H``), at the nodes of ``segments``.
        out : ndarray of float, shape (n_nodes,)
            Output coefficients.
        """
        raise NotImplementedError

    def _check_maps(self, n_nodes):
        """Raise ValueError if a parameter map does not have one value per node."""
        check_map_sizes(self._values, n_nodes, "basal friction map")


def tangent(angle):
    """``tan`` of angles in degrees, as a 1-d array (size 1 for a scalar)."""
    return np.atleast_1d(np.tan(np.radians(angle)))


def check_below(low, high, low_name, high_name, strict=True):
    """Raise ValueError unless ``low < high`` (``<=`` if not strict) at every node."""
    low, high = np.broadcast_arrays(low, high)
    ordered = np.less(low, high) if strict else np.less_equal(low, high)
    if not np.all(ordered):
        first = np.flatnonzero(~ordered)[0]
        raise ValueError(
            f"{low_name} must be {'<' if strict else '<='} {high_name} (got "
            f"{low_name} = {float(low.flat[first])!r}, {high_name} = {float(high.flat[first])!r})"
        )
