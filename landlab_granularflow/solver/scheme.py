"""The finite-volume scheme: adaptive SSP-RK2 steps of MUSCL-Rusanov fluxes.

The solver knows nothing of Landlab. It owns the state (vertical thickness
``H`` and momentum ``q = H u`` at nodes, flat arrays in node order), the
scratch arrays of a stage, and the time loop. Geometry comes from a
:class:`~landlab_granularflow.terrain.Terrain`, physics from an
:class:`~landlab_granularflow.rheology.EarthPressure` and a
:class:`~landlab_granularflow.rheology.BasalFriction`.

One stage:

1. velocities ``u = q / H``, zero in residual layers (``H`` at most
   :attr:`FiniteVolumeSolver.film_thickness`): the SSP-RK2 combination
   (step 6) leaves those of its result ready (see
   :func:`._kernels.combine_stage`);
2. velocity gradients and earth-pressure coefficients, if the closure needs
   them;
3. the cells that friction holds at rest (:func:`._kernels.mark_static`,
   :class:`.rest.RestTest`);
4. limited reconstruction and Rusanov fluxes on every face, and the wave
   speeds that choose the step in the first stage; node update without
   friction, the forces projected by ``G^-1``;
5. basal friction as an implicit projection of the predicted momentum;
6. SSP-RK2 combination, the velocities of the combined state, and the
   rows of it whose nodes all move too fast to be held, which the rest test
   of the next stage then does not read.

Rest states. Material is held at rest in two ways, exactly: a held cell
keeps its thickness and zero velocity bit for bit.

* A *residual layer* (thinner than the film thickness) has zero velocity
  and keeps its momentum at zero. It sends nothing across its faces;
  material that flows towards it enters it, upwind, so that a flow
  arriving over a residual layer takes it along again once the cell is
  thicker than the film. Its mass stays in the state and in every volume.
* A *static* cell is a cell at rest that static friction holds against
  gravity and the pressures of its neighbours (the rest test of
  :mod:`.rest`, which says when a cell is static and why the scheme needs
  it). It sends nothing across its faces and its momentum is set to zero.

Once a step leaves every velocity zero, the material is at rest
(:attr:`FiniteVolumeSolver.at_rest`) and the solver takes no further step.

Steps 3 and 4 are one pass, :func:`._kernels.sweep`, which keeps the fluxes
of a few rows in cache instead of storing them and leaves each node's rate
of change, which does not depend on the step, so that the first stage of a
step chooses the step from the wave speeds of its own sweep;
:func:`._kernels.predict` then applies the step. Every array the time loop
touches is allocated in the constructor; the kernels allocate nothing.

Every step visits only the tiles near material, the
:class:`~.region.ActiveRegion`, found again before each step; its results
are those of a sweep of the whole raster.

Numerical treatments
--------------------
Where the scheme departs from plain MUSCL-Rusanov finite volumes with
SSP-RK2 steps, and why. Each entry gives what the treatment does, its
switch (a :class:`~landlab_granularflow.options.NumericalOptions` field or
a component keyword; "none" if it is always on) and the tests that bound
its effect.

*Metric fit* (:func:`._kernels._metric_fit`). The curvature term of the
form-B equations, a cell-centred source, is multiplied by ``exp(-x^2)``,
``x`` the turn it gives the flow across one cell; where it would speed the
flow up it is also divided by ``1 + x d``, and in a concave cell it is at
most the cell's inflow over its outflow rate. Why: at a break of slope
sharper than a cell (the edge or the foot of a rock step) the source
turns the flow without bound, and a flight of steps would make energy.
Switch: none. Where the bed is smooth it changes the term by about
``x^2`` where the term slows the flow and by about ``x`` where it speeds
it up, so it vanishes as the spacing shrinks (``x`` is proportional to
it), at first order in the second case; on planes ``x = 0``.
Tests: ``tests/verification/test_metric_fit.py`` (on smooth beds the fit
vanishes at those orders), ``test_curved_path.py`` (a mass on a curved
path follows its mass-point equation) and ``test_rough_terrain.py`` (no
speed above the free fall of the relief, no energy made without
friction), all in ``tests/verification``.

*Speed slope* (:func:`landlab_granularflow.terrain._speed_slope`). The
slope that turns a node's horizontal velocity into its 3-D speed (for
friction, the hazard maps and the totals) is the central slope, but no
steeper than the gentler of the node's two facets where both fall the
same way. Why: at a rock step the central slope averages the face and the
bench, and material on the bench would be given the face's vertical
speed. Switch: none; on a plane the three slopes agree. Tests:
``tests/verification/test_rough_terrain.py``; the planar cases of
``tests/verification/test_dem_metric.py``.

*Residual layer* (:func:`._kernels.combine_stage`). Material no thicker
than the film thickness keeps zero velocity, sends nothing across its
faces and is taken along upwind by a flow that arrives over it. Why: the
velocity ``q / H`` of a vanishing layer is not defined, and such films
would otherwise creep for ever at the fronts. Switch: ``film_thickness``
(default 5e-4 times the thickest release of the first step). Tests:
``tests/verification/test_rest_states.py`` (a layer of twice the thickness
slides as the plane says; a residual layer is taken along).

*Static cells and the static-face lock* (:mod:`.rest`,
:func:`._kernels.mark_static`). A cell at rest that friction holds
against gravity and every admissible pressure of its neighbours is
static: its faces send nothing and its momentum is zero; a moving
neighbour's material enters it upwind. Why: the centred flux of a face
between a pile and a thin moving edge carries material up a flank
steeper than the friction angle for ever, so deposits never came to rest
(see the rest states above). Switch: none; on a plane steeper than the
friction angle no cell is ever static. Tests:
``tests/verification/test_rest_states.py`` (deposits come to rest, with
the runout of the scheme without the test), ``test_stopping.py`` and
``test_dam_breaks.py`` in ``tests/verification``.

*Step bounded by the acceleration* (:meth:`FiniteVolumeSolver._cfl_step`).
Besides the CFL condition the step is at most ``sqrt(cfl min(dx, dy) /
a)``, ``a`` the largest driving acceleration of the bed. Why: a mass that
starts from rest has no wave speed to limit its first steps, and its
second stage would overshoot. Switch: ``cfl``. Tests: the releases from
rest of ``tests/verification/test_dem_metric.py`` and
``test_friction.py`` keep their tolerances.

*Step halving for positivity* (:meth:`FiniteVolumeSolver._step`). A step
whose stage would drive a wet cell below zero thickness is taken again,
half as long, up to :data:`MAX_STEP_HALVINGS` times, after which the
solver raises :class:`.instability.NumericalInstabilityError`. Why:
clipping a negative thickness would create mass. Switch: none. Tests:
``tests/verification/test_invariants.py`` (mass to round-off).

*Runaway check* (:attr:`FiniteVolumeSolver.speed_limit`). A wave speed
above ten times the free-fall speed of the relief and the thickest
material, and above 1000 m/s, stops the run with
:class:`.instability.NumericalInstabilityError`, which names the node and
the time. Why: no flow can be faster than a fall through the whole
relief; such a speed is a breakdown of the numerics, and a run that went
on would write nonsense maps. Switch: none (the component sets it).
Tests: ``tests/test_robustness.py``.

*Hazard maps above the arrival depth* (:func:`._kernels.update_peaks`).
The peak speed, pressure and momentum flux count only material deeper
than ``arrival_depth``. Why: the velocities of the thinnest films at the
sharp edge of a fresh release flash to hundreds of m/s and carry no
hazard. Switch: ``arrival_depth`` (default 0.01 m). The totals that end
a run (:mod:`landlab_granularflow.stopping`) count all the material.

*Implicit friction* (step 5 above; the basal laws of
:mod:`landlab_granularflow.rheology`). Basal friction is applied after the
node update, as a projection of the predicted momentum that may stop it but
never reverse it. Why: explicit friction of a thin or slow layer changes
sign within a step and makes the momentum oscillate about zero. Switch:
none. Tests: ``tests/verification/test_friction.py`` (the centre of mass
accelerates as ``g (sin theta - mu cos theta)``; a layer below the friction
angle stays at rest).

*Regularised earth-pressure switch* (Savage-Hutter's ``strain_rate_scale``,
a parameter of the closure). ``K`` passes from active to passive through
``tanh(rate / strain_rate_scale)`` instead of a jump. Why: a jump at zero
strain rate chatters from step to step. Default 1e-4 1/s, hundreds of
times below the strain rates of real flows. Tests:
``tests/verification/test_similarity.py`` (the parabolic cap converges).

*Hydrostatic reconstruction* (off by default). Audusse et al.'s
reconstruction keeps lakes at rest on gentle beds, but in reference-plane
mode only: on a steep DEM its first-order bed step clips gravity. Switch:
``hydrostatic_reconstruction``. Tests:
``tests/verification/test_invariants.py`` (a lake at rest over bumps
stays at rest with it, and not without it).
"""

import math

import numpy as np

from . import _kernels as kernels
from .geometry import driving_acceleration
from .geometry import outflow_cells
from .geometry import sweep_terrain
from .instability import instability_error
from .law_inputs import LawInputs
from .layout import looped_partners
from .layout import node_table
from .region import ActiveRegion
from .region import every_node
from .rest import RestTest

#: How often a step is halved before the solver gives up on positivity.
MAX_STEP_HALVINGS = 30


class FiniteVolumeSolver:
    """Second-order finite volumes for shallow granular flow on a raster.

    Parameters
    ----------
    kind : ndarray of int, shape (n_rows, n_cols)
        Node kinds: ``ACTIVE`` cells are evolved, ``OPEN`` nodes are outflow
        boundaries, ``WALL`` nodes reflect, ``LOOPED`` perimeter nodes are
        periodic (each stands for the cell next to the opposite edge). The
        perimeter must not be ``ACTIVE``.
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
    speed_limit : float, optional
        Wave speed (m/s) above which the state counts as run away and the
        solver stops with :class:`.instability.NumericalInstabilityError`;
        default none.
    active_region : bool, optional
        Advance only the tiles near material (default); False sweeps the
        whole raster every step, with the same results. Rasters with looped
        boundaries are always swept whole (material crosses the seam).
    dtype : {numpy.float64, numpy.float32}, optional
        Storage of the state and of the per-node arrays of a stage. The
        arithmetic is in double precision either way; single-precision
        storage halves the memory traffic and rounds every stored value to
        about 7 digits (``benchmarks/README.md`` measures what that costs).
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
        speed_limit=math.inf,
        active_region=True,
        dtype=np.float64,
    ):
        self._n_rows, self._n_cols = kind.shape
        self._dtype = np.dtype(dtype)
        if self._dtype not in (np.float64, np.float32):
            raise ValueError(f"dtype must be float64 or float32 (got {self._dtype})")
        self.set_geometry(kind, terrain)
        self._dx, self._dy = (float(s) for s in spacing)
        self.earth_pressure = earth_pressure
        self.basal_friction = basal_friction
        self.cfl = cfl
        self.speed_limit = float(speed_limit)
        self.film_thickness = film_thickness
        self._seed_form = {"seed": True, "conservative": False}[pressure_form]
        self._well_balanced = bool(hydrostatic_reconstruction)
        self._centripetal = 1.0 if centripetal_friction else 0.0

        n = self._kind.size
        # The state, the stage state and the velocities: the arrays that
        # hold the dry state (zeros) outside the active region, one array
        # so that the region can clear them in one pass.
        self._dry_outside = node_table(8, n, self._dtype)
        self.thickness, self.qx, self.qy, self.u, self.v = self._dry_outside[:5, :n]
        self._stage_state = tuple(self._dry_outside[5:, :n])
        self._track_region = bool(active_region)
        self._region = ActiveRegion(
            (self._n_rows, self._n_cols),
            kernels.BAND_ROWS,
            track=self._track_region and not self._ghosts.size,
        )
        # What a stage predicts, one array so that the kernel takes one
        # argument for it; the rows are named views.
        self._prediction = node_table(kernels.N_PREDICTED_ROWS, n, self._dtype)
        self._predicted = tuple(
            self._prediction[row, :n]
            for row in (kernels.PREDICTED_THICKNESS, kernels.PREDICTED_QX, kernels.PREDICTED_QY)
        )
        self._speed = self._prediction[kernels.PREDICTED_SPEED, :n]
        self._normal_load = self._prediction[kernels.PREDICTED_NORMAL_LOAD, :n]
        self._normal_thickness = self._prediction[kernels.PREDICTED_NORMAL_THICKNESS, :n]
        self._factor = np.zeros(n, dtype=self._dtype)
        # Cells that friction holds at rest (see kernels.mark_static).
        self._rest = RestTest(n, self._n_rows, earth_pressure.rest_range(), self._dtype)
        # Nodes that moved or changed in the last step (None: no step since
        # the state was set), and the time at which the state came to rest.
        self._moving = None
        self.came_to_rest = None
        # The last step, s: material slower than static friction stops in it
        # counts as at rest (see kernels.mark_static).
        self._last_step = 0.0
        self._kx = np.ones(n, dtype=self._dtype)
        self._ky = np.ones(n, dtype=self._dtype)
        self._gradients = np.zeros((4, n), dtype=self._dtype)
        # Scratch for carrying coefficients that are a material history.
        self._moved_coefficients = (
            node_table(2, n, self._dtype)
            if earth_pressure.carries_history
            else np.zeros((2, 0), dtype=self._dtype)
        )
        n_bands = kernels.band_count(self._n_rows)
        self._band_speed = np.zeros((n_bands, 2))
        self._band_outflow = np.zeros(n_bands)
        self._scratch = tuple(
            np.zeros(shape) for shape in kernels.scratch_shapes(self._n_rows, self._n_cols)
        )

    def set_geometry(self, kind, terrain):
        """Replace the node kinds and the bed geometry (same raster shape)."""
        if kind.shape != (self._n_rows, self._n_cols):
            raise ValueError(f"kind has shape {kind.shape}, expected {self.shape}")
        if np.any(kind[[0, -1], :] == kernels.ACTIVE) or np.any(
            kind[:, [0, -1]] == kernels.ACTIVE
        ):
            raise ValueError("perimeter nodes cannot be evolved cells")
        self._kind = np.ascontiguousarray(kind, dtype=np.int8).ravel()
        self._boundary_nodes, self._boundary_start = outflow_cells(kind)
        self._ghosts, self._partners = looped_partners(kind)
        # The first call, from the constructor, comes before the region and
        # the rest test exist.
        if hasattr(self, "_region"):
            self._region.set_tracking(self._track_region and not self._ghosts.size)
            self._rest.forget_static_friction()
            self._rest.forget_moving_rows()
        self.terrain = terrain
        # Basal pressure per unit bulk density and vertical thickness, for
        # closures that read the pressure (LawInputs.pressure_gravity).
        self._pressure_gravity = np.ascontiguousarray(
            terrain.rows[kernels.NORMAL_GRAVITY] * terrain.cosine, dtype=self._dtype
        )
        # For the acceleration bound of the step (see _cfl_step).
        self._acceleration = driving_acceleration(terrain, self._kind)
        self._terrain_arrays = sweep_terrain(terrain, self._dtype)

    @property
    def dtype(self):
        """Storage type of the state."""
        return self._dtype

    @property
    def has_looped_nodes(self):
        """True if the raster has looped (periodic) boundary nodes."""
        return bool(self._ghosts.size)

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
    def segments(self):
        """Node ranges ``(start, stop)`` of the active region (see :mod:`.region`)."""
        return self._region.segments

    @property
    def material_segments(self):
        """Node ranges outside which the state is dry (zeros).

        The active region; every node of a raster with looped nodes, which
        hold copies of the cells they stand for.
        """
        return every_node(self._kind.size) if self.has_looped_nodes else self.segments

    def take_touched(self):
        """Node ranges the solver may have changed since the last call.

        The state of every other node is what it was then; see
        :meth:`.region.ActiveRegion.take_touched`. On a raster with looped
        nodes that is every node: :meth:`advance` copies cells onto the
        looped nodes of the perimeter, which no region holds.
        """
        touched = self._region.take_touched()
        return every_node(self._kind.size) if self.has_looped_nodes else touched

    @property
    def at_rest(self):
        """True if the last step left every velocity zero: the material is at rest.

        Friction then holds every cell, the static ones exactly and the
        others within the step. :meth:`advance` takes no further step: it
        would leave a static deposit as it is, and between cells that
        friction stops within each step the centred flux would only creep
        material at zero velocity, which is numerical, not physical. False
        until a step has been taken from a state set by :meth:`set_state`.
        """
        return self._moving == 0

    @property
    def active_node_count(self):
        """Number of nodes the next step visits."""
        return self._region.n_nodes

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
        self._dry_outside.fill(0.0)
        np.copyto(self.thickness, np.where(active, thickness, 0.0))
        np.multiply(self.thickness, np.where(active, u, 0.0), out=self.qx)
        np.multiply(self.thickness, np.where(active, v, 0.0), out=self.qy)
        self._find_region(everywhere=True)
        self._update_velocity(self.thickness, self.qx, self.qy)
        self._forget_rest()

    def _forget_rest(self):
        """A state set from outside: no step has shown it at rest, and every cell
        at rest may be held."""
        self._moving = None
        self.came_to_rest = None
        self._rest.forget()

    def checkpoint(self):
        """The exact state, for a restart: a dict of arrays (copies).

        ``thickness``, ``qx``, ``qy``, ``u``, ``v`` and the earth-pressure
        coefficients ``kx``, ``ky`` (a history for closures that carry one).
        """
        names = ("thickness", "qx", "qy", "u", "v")
        state = {name: getattr(self, name).copy() for name in names}
        return {**state, "kx": self._kx.copy(), "ky": self._ky.copy()}

    def restore(self, checkpoint, last_step, came_to_rest=None):
        """Continue from a :meth:`checkpoint` of a solver of the same raster.

        ``last_step`` is the length of the last step before the checkpoint,
        s: the rest test of the next step depends on it (see
        :func:`._kernels.mark_static`). ``came_to_rest`` is the checkpoint's
        :attr:`came_to_rest`: a state at rest stays so when restored.
        """
        # Only evolved cells and looped nodes (copies of cells) hold material:
        # a checkpoint of the raster with other node kinds brings none onto
        # this one's boundaries, which keeps the state dry outside the region.
        holds = (self._kind == kernels.ACTIVE) | (self._kind == kernels.LOOPED)
        for name in ("thickness", "qx", "qy", "u", "v"):
            np.copyto(getattr(self, name), np.where(holds, checkpoint[name], 0.0))
        np.copyto(self._kx, checkpoint["kx"])
        np.copyto(self._ky, checkpoint["ky"])
        # The other state arrays are scratch of a step; the region is found
        # afresh (it does not change the results).
        for stage in self._stage_state:
            stage.fill(0.0)
        self._find_region(everywhere=True)
        self._update_velocity(self.thickness, self.qx, self.qy)
        self._forget_rest()
        self._moving = None if came_to_rest is None else 0
        self.came_to_rest = came_to_rest
        self._last_step = float(last_step)

    def _find_region(self, everywhere=False):
        self._region.find(self.thickness, self._dry_outside, everywhere=everywhere)

    def stable_time_step(self):
        """Largest step (s) that the CFL condition allows for the current state."""
        state = (self.thickness, self.qx, self.qy)
        # The velocities of the state are in u and v (set_state, restore and
        # every step leave them), so asking for the step changes nothing.
        self._find_region()
        self._coefficients(state)
        self._sweep(state)
        return self._cfl_step(math.inf, math.nan)

    def advance(self, duration, *, start_time=0.0, peaks=None, until=None):
        """Advance the state by exactly ``duration`` seconds, or until ``until()`` holds.

        A state at rest (see :attr:`at_rest`) is not stepped further;
        :attr:`came_to_rest` is then the time (on the clock of
        ``start_time``) from which it has not changed.

        Parameters
        ----------
        duration : float
            Time to simulate, s (> 0).
        start_time : float, optional
            Time of the current state, s, for the hazard maps.
        peaks : HazardPeaks, optional
            Running maxima updated after every step.
        until : callable, optional
            Called as ``until(time)`` after every step but one that ends
            the call anyway, ``time`` being the step's end (on the clock of
            ``start_time``) and ``peaks`` updated; the call ends after the
            first step for which it returns True (a stop criterion, see
            :mod:`landlab_granularflow.stopping`).

        Returns
        -------
        steps : int
            Number of SSP-RK2 steps taken.
        outflow : float
            Volume that left through open boundaries, m^3.
        last_step : float
            Length of the last step taken (this call's or before), s.
        elapsed : float
            Time simulated, s: ``duration``, or less where ``until`` ended
            the call (or the state came to rest: it is then at rest for the
            rest of ``duration``, and ``duration`` is returned).
        """
        elapsed = 0.0
        steps = 0
        outflow = 0.0
        dt = self._last_step
        ended = False
        while elapsed < duration:
            if self.at_rest:
                break
            remaining = duration - elapsed
            dt, lost = self._step(remaining, start_time + elapsed)
            # Land exactly on ``duration`` whatever the rounding of the sum.
            elapsed = duration if dt >= remaining else elapsed + dt
            if self.at_rest:
                self.came_to_rest = start_time + elapsed
            outflow += lost
            steps += 1
            if peaks is not None:
                peaks.update(start_time + elapsed, self)
            if until is not None and elapsed < duration and until(start_time + elapsed):
                ended = True
                break
        if not ended:
            elapsed = duration
        if self._ghosts.size:
            # The looped nodes show the state they stand for.
            for values in (self.thickness, self.qx, self.qy, self.u, self.v, self._kx, self._ky):
                kernels.fill_looped(self._ghosts, self._partners, values)
        return steps, outflow, dt, elapsed

    def _step(self, remaining, time):
        """One SSP-RK2 step of at most ``remaining`` s; returns its length and outflow.

        The step is chosen from the state at its start (:meth:`_cfl_step`).
        If a stage would drive a wet cell's thickness below zero (the flow
        sped up within the step), the step is taken again, half as long:
        clipping the negative thickness would create mass. The state is
        untouched until both stages have passed.
        """
        self._find_region()
        stage = self._stage_state
        state = (self.thickness, self.qx, self.qy)
        longest = remaining
        for _ in range(MAX_STEP_HALVINGS):
            dt, out_first, overshot = self._stage(state, None, longest, time)
            if not overshot:
                self._combine(0.0, stage, stage, self._last_step)
                _, out_second, overshot = self._stage(stage, dt, longest, time)
            if not overshot:
                break
            longest = 0.5 * dt
        else:
            raise self._instability(time, float(self._band_speed.max()), positivity=True)
        self._moving = self._combine(0.5, state, state, dt)
        self._last_step = dt
        if self.earth_pressure.carries_history:
            self._carry_coefficients(dt)
        return dt, 0.5 * dt * (out_first + out_second)

    def _carry_coefficients(self, dt):
        """Move history coefficients with the flow, then strain them (see EarthPressure)."""
        kernels.velocity_gradients(
            self.segments, self._n_cols, self._dx, self._dy, self.thickness, self.u, self.v,
            self._kind, self.film_thickness, self.earth_pressure.needs_shear_rates,
            self._gradients,
        )  # fmt: skip
        kernels.carry_coefficients(
            self.segments, self._n_cols, self._dx, self._dy, dt, self.thickness, self.u,
            self.v, self._kind, self.film_thickness, self._kx, self._ky,
            self._moved_coefficients,
        )  # fmt: skip
        self.earth_pressure.evolve(
            self._law_inputs(self.thickness, self._gradients), dt, self._kx, self._ky
        )

    def _combine(self, keep, old, out, last_step):
        """SSP-RK2 combination of ``old`` and the prediction into ``out``.

        Also leaves the velocities of ``out`` in :attr:`u` and :attr:`v`,
        and the rows that move in ``out`` for its rest test, which follows a
        step of ``last_step`` s (see :meth:`.RestTest.found_moving_rows`);
        returns the number of nodes that move in ``out``.
        """
        slow_bound = self._rest.slow_bound(last_step)
        moving = kernels.combine_stage(
            self.segments, self._n_cols, keep, *old, *self._predicted, self._factor,
            self._rest.static, self._kind, self.film_thickness, slow_bound, *out, self.u,
            self.v, self._rest.moving_segments, self._rest.moving_rows,
        )  # fmt: skip
        self._rest.found_moving_rows(
            out[0], self.film_thickness, slow_bound, (self._ghosts, self._partners)
        )
        return moving

    def _update_velocity(self, thickness, qx, qy):
        """Velocities of a state, residual layers held (see kernels.velocities)."""
        self._rest.forget_moving_rows()
        kernels.velocities(
            self.segments, thickness, qx, qy, self.film_thickness, self.u, self.v
        )

    def _coefficients(self, state):
        """Earth-pressure coefficients of a state whose velocities are in u, v.

        Then the looped boundary nodes, if any, take their copies of the
        state, its velocities and coefficients.
        """
        gradients = None
        if self.earth_pressure.needs_velocity_gradients:
            gradients = self._gradients
            kernels.velocity_gradients(
                self.segments, self._n_cols, self._dx, self._dy, state[0], self.u, self.v,
                self._kind, self.film_thickness, self.earth_pressure.needs_shear_rates,
                gradients,
            )  # fmt: skip
        self.earth_pressure.coefficients(self._law_inputs(state[0], gradients), self._kx, self._ky)
        if self._ghosts.size:
            for values in (*state, self.u, self.v, self._kx, self._ky):
                kernels.fill_looped(self._ghosts, self._partners, values)

    def _sweep(self, state):
        """Face fluxes, wave speeds and rates of change of ``state``.

        See :func:`._kernels.sweep`; the coefficients and the velocities in
        :attr:`u` and :attr:`v` must be those of the state.
        """
        # The kernel writes the bands it visits only.
        self._band_outflow.fill(0.0)
        self._band_speed.fill(0.0)
        kernels.sweep(
            self._n_cols, self._dx, self._dy, state[0], self.u, self.v, self._kx, self._ky,
            self._kind, *self._terrain_arrays, self._rest.static, self.film_thickness,
            self._centripetal, self._seed_form, self._well_balanced, not self._seed_form,
            self._boundary_nodes, self._boundary_start, self._region.bands,
            self._region.spans, *self._scratch, self._band_speed, self._band_outflow,
            self._prediction,
        )  # fmt: skip

    def _mark_static(self, state, fresh):
        """Flag the cells of ``state`` that friction holds at rest (see :meth:`.RestTest.mark`)."""
        looped = (self._ghosts, self._partners)
        self._rest.update_static_friction(self.basal_friction, self._law_inputs(state[0]), looped)
        self._rest.mark(
            self.segments, (self._n_cols, self._dx, self._dy),
            (state[0], self.u, self.v, self._kx, self._ky), (self._kind, *self._terrain_arrays),
            (self.film_thickness, self._well_balanced, self._last_step), looped, fresh,
        )  # fmt: skip

    def _cfl_step(self, remaining, time):
        """The step: the CFL condition of the state, and an acceleration bound.

        The CFL condition reads the wave speeds at the start of the step; a
        mass that starts from rest gains ``a dt`` within it, and the second
        SSP-RK2 stage would then overshoot (and clipping its negative
        thicknesses would create mass). The step is therefore also kept
        below ``sqrt(cfl min(dx, dy) / a)``, ``a`` the largest driving
        acceleration of the bed, so that what a step adds to the speed moves
        material less than ``cfl`` cells.
        """
        fastest = self._band_speed.max(axis=0)
        rate = fastest[0] / self._dx + fastest[1] / self._dy
        if not math.isfinite(rate) or fastest.max() > self.speed_limit:
            raise self._instability(time, fastest.max())
        if rate <= 0.0:
            return remaining
        dt = self.cfl / rate
        if self._acceleration > 0.0:
            dt = min(dt, math.sqrt(self.cfl * min(self._dx, self._dy) / self._acceleration))
        return min(dt, remaining)

    def _stage(self, state, dt, remaining, time):
        """One stage from ``state``; returns the step, the outflow rate (m^3/s)
        and the number of wet cells it would drive below zero thickness.

        ``dt`` is None for the first stage of a step, which chooses the step.
        """
        self._coefficients(state)
        self._mark_static(state, fresh=dt is None)
        self._sweep(state)
        if dt is None:
            dt = self._cfl_step(remaining, time)
        overshot = self._predict(state, dt)
        return dt, float(self._band_outflow.sum()), overshot

    def _instability(self, time, fastest, positivity=False):
        """The error for a state that is not finite or runs away (see :mod:`.instability`)."""
        if positivity:
            cause = (
                f"no step down to 2^-{MAX_STEP_HALVINGS} of the CFL step keeps the thickness "
                "positive"
            )
        else:
            cause = f"a wave speed of {fastest:.4g} m/s, above the limit of {self.speed_limit:.4g}"
        return instability_error(time, self.thickness, self.u, self.v, self._n_cols, cause)

    def _predict(self, state, dt):
        """The prediction after ``dt`` from the last sweep's rates, and its friction factor.

        Returns the number of wet cells the step would drive below zero
        thickness (see :func:`._kernels.predict`).
        """
        overshot = kernels.predict(
            self.segments, dt, *state, self._kind, self._terrain_arrays[0], self._prediction
        )
        self.basal_friction.friction_factor(self._law_inputs(state[0]), dt, self._factor)
        return overshot

    def _law_inputs(self, thickness, gradients=None):
        """What the laws read of a stage of ``thickness`` (see :class:`.LawInputs`).

        The predicted speed, load and bed-normal thickness are those of the
        last prediction; ``gradients`` are given where they were computed.
        """
        return LawInputs(
            self.segments, thickness, self.terrain.cosine, self._pressure_gravity, gradients,
            self._speed, self._normal_load, self._normal_thickness,
        )  # fmt: skip
