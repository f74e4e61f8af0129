"""A solver with an operator split after every step: the hook of bed entrainment.

:class:`OperatorSplitSolver` is a
:class:`~landlab_granularflow.solver.scheme.FiniteVolumeSolver` that, after
each SSP-RK2 step, hands itself and the step to a callable given by its
owner (the component's
:class:`~landlab_granularflow.bed_erosion.BedErosion`), which may add to the
thickness and lower the bed in place, and then takes the velocities of the
changed state. The solver stays free of Landlab and of what the hook does;
the plain :class:`FiniteVolumeSolver`, which runs without entrainment, is
untouched by it.

Why a split after the step is accurate enough: a step erodes a small part of
the flow (the McDougall-Hungr law adds ``E_s |u| dt`` of its thickness, at most
``E_s cfl dx``: 0.02 for ``E_s = 0.01`` 1/m on a 5 m raster at a Courant
number of 0.4), so the splitting error, of first order in ``dt`` like the
coupling of friction and flux within a stage, stays small against the change
of the flow over a step. The split step itself is exact for that law: with
the momentum held, ``H |u| = |q|`` does not change while material is added,
so the rate of the step's start holds throughout it.
"""

from . import _kernels as kernels
from .scheme import FiniteVolumeSolver


class OperatorSplitSolver(FiniteVolumeSolver):
    """A :class:`FiniteVolumeSolver` that calls ``after_step`` after every step.

    Parameters
    ----------
    *args, **kwargs
        Those of :class:`FiniteVolumeSolver`.
    after_step : callable
        ``after_step(solver, dt)``, called after each step of ``dt`` s with
        the state and the velocities of its result. It may add to
        :attr:`thickness` (the momentum ``qx, qy`` is left as it is: what it
        adds joins at rest) and lower :attr:`bed` in place; the solver then
        takes the velocities ``q / H`` of the new state. It must not change
        the thickness of dry nodes (the active region would not follow).
    """

    def __init__(self, *args, after_step, **kwargs):
        self.after_step = after_step
        super().__init__(*args, **kwargs)

    def set_geometry(self, kind, terrain):
        super().set_geometry(kind, terrain)
        # The solver's own copy of the bed the sweep reads (it may be a view
        # of the caller's elevation), for the hook to lower in place.
        table, bed, *faces = self._terrain_arrays
        self._terrain_arrays = (table, bed.copy(), *faces)

    @property
    def bed(self):
        """Bed elevation that the sweep reads for the free surface, m (writable).

        Lowering it in place keeps the free surface ``H + b`` of the
        reconstruction where it is when material moves from the bed into
        the flow; the slopes, cosines and gravity of the terrain are those
        of the geometry last set (:meth:`set_geometry`).
        """
        return self._terrain_arrays[1]

    def basal_drag(self, nodes, dt):
        """Basal shear stress per unit flow density at ``nodes`` in the last stage, m^2/s^2.

        ``h |U*| (1 - f) / dt`` from the implicit friction projection of the
        last stage (``h`` the predicted bed-normal thickness, ``|U*|`` the
        predicted speed, ``f`` the friction factor): the momentum per unit
        bed area that basal friction took in the step, over the step,
        whatever the basal law. ``dt`` is the step, s.
        """
        normal_thickness = self._prediction[kernels.PREDICTED_NORMAL_THICKNESS, nodes]
        speed = self._prediction[kernels.PREDICTED_SPEED, nodes]
        return normal_thickness * speed * (1.0 - self._factor[nodes]) / dt

    def _step(self, remaining, time):
        dt, outflow = super()._step(remaining, time)
        self.after_step(self, dt)
        self._update_velocity(self.thickness, self.qx, self.qy)
        if self.has_looped_nodes:
            # The looped nodes' bed stands for that of their partner cells.
            kernels.fill_looped(self._ghosts, self._partners, self.bed)
        return dt, outflow
