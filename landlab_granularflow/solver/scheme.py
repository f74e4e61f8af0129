"""The finite-volume scheme: adaptive SSP-RK2 steps of MUSCL-Rusanov fluxes.

The solver knows nothing of Landlab. It owns the state (vertical thickness
``H`` and momentum ``q = H u`` at nodes, flat arrays in node order), the
scratch arrays of a stage, and the time loop. Geometry comes from a
:class:`~landlab_granularflow.terrain.Terrain`, physics from an
:class:`~landlab_granularflow.rheology.EarthPressure` and a
:class:`~landlab_granularflow.rheology.BasalFriction`.

One stage (spec section 5, ``dem_metric.md`` section 3.2):

1. desingularised velocities ``u = q / H`` (Kurganov-Petrova);
2. velocity gradients and earth-pressure coefficients, if the closure needs
   them;
3. limited reconstruction and Rusanov fluxes on every face;
4. node update without friction, the forces projected by ``G^-1``;
5. basal friction as an implicit projection of the predicted momentum;
6. the static-face lock: faces between cells that friction holds at rest
   (or dry ones) carry no flux, and step 4-5 are repeated once if any cell
   is static;
7. SSP-RK2 combination.
"""

import math

import numpy as np

from . import _kernels as kernels


class NumericalInstabilityError(RuntimeError):
    """The state became non-finite; carries the time at which it happened."""


class FiniteVolumeSolver:
    """Second-order finite volumes for shallow granular flow on a raster.

    Parameters
    ----------
    kind : ndarray of int, shape (n_rows, n_cols)
        Node kinds: ``ACTIVE`` cells are evolved, ``OPEN`` nodes are outflow
        boundaries, ``WALL`` nodes reflect. The perimeter must not be
        ``ACTIVE``.
    spacing : tuple of float
        ``(dx, dy)``, m.
    terrain : Terrain
        Bed geometry.
    earth_pressure : EarthPressure
        Lateral stress closure.
    basal_friction : BasalFriction
        Basal friction law.
    cfl : float
        Courant number of the adaptive step, in (0, 0.5].
    film_thickness : float
        Thickness ``eps_h`` below which a cell counts as dry, m.
    pressure_form : {"seed", "conservative"}
        ``"seed"`` applies each node's own K to the gradient of
        ``1/2 g_n h^2`` (K outside the derivative, the seed paper's Eq. 1);
        ``"conservative"`` puts the face-averaged K inside the flux.
    hydrostatic_reconstruction : bool
        Second-order hydrostatic reconstruction of the bed (Audusse et al.
        2004), for lakes at rest on gentle beds.
    centripetal_friction : bool
        Include the centripetal acceleration ``c kappa`` in the basal normal
        load.
    """

    def __init__(
        self,
        kind,
        spacing,
        terrain,
        earth_pressure,
        basal_friction,
        *,
        cfl,
        film_thickness,
        pressure_form,
        hydrostatic_reconstruction,
        centripetal_friction,
    ):
        self._n_rows, self._n_cols = kind.shape
        self.set_geometry(kind, terrain)
        self._dx, self._dy = (float(s) for s in spacing)
        self.earth_pressure = earth_pressure
        self.basal_friction = basal_friction
        self.cfl = cfl
        self.film_thickness = film_thickness
        self._seed_form = {"seed": True, "conservative": False}[pressure_form]
        self._well_balanced = bool(hydrostatic_reconstruction)
        self._centripetal = 1.0 if centripetal_friction else 0.0

        n = self._kind.size
        self.thickness = np.zeros(n)
        self.qx = np.zeros(n)
        self.qy = np.zeros(n)
        self.u = np.zeros(n)
        self.v = np.zeros(n)
        self._stage_state = (np.zeros(n), np.zeros(n), np.zeros(n))
        self._predicted = (np.zeros(n), np.zeros(n), np.zeros(n))
        self._speed = np.zeros(n)
        self._normal_load = np.zeros(n)
        self._normal_thickness = np.zeros(n)
        self._factor = np.zeros(n)
        self._static = np.zeros(n, dtype=np.uint8)
        self._kx = np.ones(n)
        self._ky = np.ones(n)
        self._gradients = np.zeros((4, n))
        self._flux_x = np.zeros((5, n))
        self._flux_y = np.zeros((5, n))
        self._row_speed = np.zeros((self._n_rows, 2))

    def set_geometry(self, kind, terrain):
        """Replace the node kinds and the bed geometry (same raster shape)."""
        if kind.shape != (self._n_rows, self._n_cols):
            raise ValueError(f"kind has shape {kind.shape}, expected {self.shape}")
        if np.any(kind[[0, -1], :] == kernels.ACTIVE) or np.any(
            kind[:, [0, -1]] == kernels.ACTIVE
        ):
            raise ValueError("perimeter nodes cannot be evolved cells")
        self._kind = np.ascontiguousarray(kind, dtype=np.int8).ravel()
        self.terrain = terrain

    @property
    def shape(self):
        """``(n_rows, n_cols)`` of the raster."""
        return self._n_rows, self._n_cols

    @property
    def kind(self):
        """Node kinds, flat (read-only view)."""
        view = self._kind.view()
        view.flags.writeable = False
        return view

    @property
    def earth_pressure_coefficients(self):
        """``(K_x, K_y)`` at nodes from the last stage (read-only views)."""
        views = (self._kx.view(), self._ky.view())
        for view in views:
            view.flags.writeable = False
        return views

    def set_state(self, thickness, u, v):
        """Set the vertical thickness (m) and horizontal velocity (m/s)."""
        active = self._kind == kernels.ACTIVE
        np.copyto(self.thickness, np.where(active, thickness, 0.0))
        np.multiply(self.thickness, np.where(active, u, 0.0), out=self.qx)
        np.multiply(self.thickness, np.where(active, v, 0.0), out=self.qy)
        self._update_velocity(self.thickness, self.qx, self.qy)

    def volume(self):
        """Volume of material on the evolved cells, m^3."""
        return float(self.thickness.sum()) * self._dx * self._dy

    def stable_time_step(self):
        """Largest step (s) that the CFL condition allows for the current state."""
        self._fluxes(self.thickness, self.qx, self.qy)
        return self._cfl_step(math.inf)

    def advance(self, duration, *, start_time=0.0, peaks=None):
        """Advance the state by exactly ``duration`` seconds.

        Parameters
        ----------
        duration : float
            Time to simulate, s (> 0).
        start_time : float, optional
            Time of the current state, s, for the hazard maps.
        peaks : HazardPeaks, optional
            Running maxima updated after every step.

        Returns
        -------
        steps : int
            Number of SSP-RK2 steps taken.
        outflow : float
            Volume that left through open boundaries, m^3.
        last_step : float
            Length of the last step, s.
        """
        elapsed = 0.0
        steps = 0
        outflow = 0.0
        dt = 0.0
        while elapsed < duration:
            remaining = duration - elapsed
            dt, lost = self._step(remaining, start_time + elapsed)
            # Land exactly on ``duration`` whatever the rounding of the sum.
            elapsed = duration if dt >= remaining else elapsed + dt
            outflow += lost
            steps += 1
            self._update_velocity(self.thickness, self.qx, self.qy)
            if peaks is not None:
                peaks.update(start_time + elapsed, self)
        return steps, outflow, dt

    def _step(self, remaining, time):
        stage = self._stage_state
        dt, out_first = self._stage((self.thickness, self.qx, self.qy), None, remaining, time)
        kernels.combine_stage(
            self._n_cols, 0.0, *stage, *self._predicted, self._factor,
            self._static, self._kind, *stage,
        )  # fmt: skip
        _, out_second = self._stage(stage, dt, remaining, time)
        kernels.combine_stage(
            self._n_cols, 0.5, self.thickness, self.qx, self.qy, *self._predicted,
            self._factor, self._static, self._kind, self.thickness, self.qx, self.qy,
        )  # fmt: skip
        return dt, 0.5 * dt * (out_first + out_second)

    def _update_velocity(self, thickness, qx, qy):
        kernels.desingularised_velocity(
            self._n_cols, thickness, qx, qy, self.film_thickness, self.u, self.v
        )

    def _fluxes(self, thickness, qx, qy):
        self._update_velocity(thickness, qx, qy)
        if self.earth_pressure.needs_velocity_gradients:
            kernels.velocity_gradients(
                self._n_cols, self._dx, self._dy, thickness, self.u, self.v,
                self._kind, self.film_thickness, self._gradients,
            )  # fmt: skip
        self.earth_pressure.coefficients(self._gradients, self._kx, self._ky)
        t = self.terrain
        kernels.face_fluxes(
            self._n_cols, thickness, self.u, self.v, t.bed, self._kx, self._ky,
            self._kind, t.face_gravity_x, t.face_gravity_y, t.face_nu_x, t.face_nu_y,
            self._well_balanced, not self._seed_form, self._flux_x, self._flux_y,
            self._row_speed,
        )  # fmt: skip

    def _cfl_step(self, remaining):
        rate = self._row_speed[:, 0].max() / self._dx + self._row_speed[:, 1].max() / self._dy
        if not math.isfinite(rate):
            raise NumericalInstabilityError("non-finite wave speed in the flow state")
        if rate <= 0.0:
            return remaining
        return min(self.cfl / rate, remaining)

    def _stage(self, state, dt, remaining, time):
        thickness, qx, qy = state
        self._fluxes(thickness, qx, qy)
        if dt is None:
            try:
                dt = self._cfl_step(remaining)
            except NumericalInstabilityError as error:
                raise NumericalInstabilityError(f"{error} at t = {time:.6g} s") from None
        outflow = self._predict(thickness, qx, qy, dt, lock=False)
        if kernels.mark_static(
            self._n_cols, thickness, qx, qy, self._factor, self._kind,
            self.film_thickness, self._static,
        ):  # fmt: skip
            outflow = self._predict(thickness, qx, qy, dt, lock=True)
        return dt, outflow

    def _predict(self, thickness, qx, qy, dt, lock):
        """Node update and friction factor; returns the outflow rate, m^3/s."""
        t = self.terrain
        outflow = kernels.node_update(
            self._n_cols, self._dx, self._dy, dt, thickness, qx, qy, self.u, self.v,
            self._kx, self._ky, self._kind, t.table, self._flux_x, self._flux_y,
            t.bed, self._static, lock, self.film_thickness, self._centripetal,
            self._seed_form, self._well_balanced, *self._predicted, self._speed,
            self._normal_load,
        )  # fmt: skip
        np.multiply(t.cosine, self._predicted[0], out=self._normal_thickness)
        self.basal_friction.friction_factor(
            self._speed, self._normal_load, self._normal_thickness, dt, self._factor
        )
        return outflow
