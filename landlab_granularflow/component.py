r"""The ``ShallowGranularFlow`` Landlab component.

A thin shell: it validates parameters, builds the laws, and leaves the
solver and the fields to :class:`~landlab_granularflow.solver_link.SolverLink`.

Mass and momentum of a thin layer of granular material are integrated
over its depth (Savage & Hutter 1989) and solved with second-order
finite volumes on a :class:`~landlab.RasterModelGrid`: MUSCL
reconstruction with a minmod limiter, Rusanov fluxes, SSP-RK2 time
stepping with an adaptive CFL step, basal friction as an implicit
projection (material stops exactly and never reverses), and rest states
that are exact: residual layers thinner than the film thickness and
cells that static friction holds stay where they are (see
:mod:`landlab_granularflow.solver.scheme`).

**DEM mode** (``reference_slope=None``, the default) runs on the real
terrain with a metric-consistent Cartesian formulation: distances and
volumes are horizontal, the state is the vertical thickness
:math:`H = h / \cos\theta` and the horizontal components :math:`u` of the
bed-tangent velocity, and gravity, pressure and friction are projected
with the surface metric (the variables of Hergarten & Robl 2015), so a
mass on any plane moves a horizontal distance equal to its along-slope
distance times :math:`\cos\theta`:

.. math::

    \partial_t H + \nabla\cdot(H u) = 0

    \partial_t (H u) + \nabla\cdot(H u\otimes u) =
        G^{-1}\left(-g H \nabla b - \nabla\cdot\Pi\right)
        - c^2 (u^T \nabla\nabla b\, u) H \nabla b - T_b

with :math:`c = \cos\theta`, :math:`G^{-1} = I - c^2 \nabla b \nabla b^T`,
:math:`\Pi = \tfrac12 g c^2 H^2\,\mathrm{diag}(K_x, K_y)` and the basal
traction :math:`T_b` along the 3-D velocity.

**Reference-plane mode** (``reference_slope=theta``) is the classical
Savage-Hutter setting of the seed paper's Eq. (1): the grid's x axis
points down a plane inclined at :math:`\theta`, and
``topographic__elevation`` is a small bed :math:`b` above that plane.

The lateral stress closure (``rheology``) gives the earth-pressure
coefficients :math:`K_x, K_y`; the basal law (``basal_friction``) gives
:math:`T_b`. Both can be named by a string or passed as objects from
:mod:`landlab_granularflow.rheology`.

Boundaries follow Landlab's node status: closed nodes are walls that
reflect the flow, fixed-value and fixed-gradient nodes are open and let
material leave; the volume that leaves is accounted in
:attr:`ShallowGranularFlow.volume_outflow`. Open boundary nodes hold no
material.

References
----------
Savage, S. B., Hutter, K. (1989). The motion of a finite mass of granular
material down a rough incline. Journal of Fluid Mechanics 199, 177-215.
https://doi.org/10.1017/S0022112089000340

Hergarten, S., Robl, J. (2015). Modelling rapid mass movements using the
shallow water equations in Cartesian coordinates. Natural Hazards and
Earth System Sciences 15, 671-685.
https://doi.org/10.5194/nhess-15-671-2015

Mangeney-Castelnau, A., Vilotte, J.-P., Bristeau, M.-O., Perthame, B.,
Bouchut, F., Simeoni, C., Yerneni, S. (2003). Numerical modeling of
avalanches based on Saint Venant equations using a kinetic scheme.
Journal of Geophysical Research 108(B11), 2527.
https://doi.org/10.1029/2002JB002024
"""

import inspect
import math

import numpy as np
from landlab import Component
from landlab import RasterModelGrid

from . import rheology as _rheology
from .bed_erosion import BedErosion
from .bed_erosion import MaterialBudget
from .fields import FIELDS
from .fields import PEAK_FIELDS
from .options import OPTION_UNITS
from .options import numerical_options
from .options import refuse_as_keywords
from .rheology.entrainment import build_entrainment
from .rheology.entrainment import parameter_names as entrainment_parameters
from .rheology.parameters import law_entries
from .solver import HazardPeaks
from .solver_link import SolverLink
from .validate import angle_in_degrees
from .validate import positive

#: Units of the component's own parameters that are quantities (the laws
#: and the options declare theirs).
OWN_PARAMETER_UNITS = {"reference_slope": "degree", "density": "kg m-3", "gravity": "m s-2"}


class ShallowGranularFlow(MaterialBudget, Component):
    r"""Simulate depth-averaged granular avalanches, landslides and debris flows.

    The model, its two modes (on the DEM itself and on a reference plane),
    its boundaries and its references: :mod:`landlab_granularflow.component`;
    the numerics: :mod:`landlab_granularflow.solver.scheme` and
    :class:`~landlab_granularflow.options.NumericalOptions`.

    Examples
    --------
    A pile released on a 30 degree reference plane inside walls:

    >>> import numpy as np
    >>> from landlab import RasterModelGrid
    >>> from landlab_granularflow import ShallowGranularFlow
    >>> grid = RasterModelGrid((5, 8), xy_spacing=1.0)
    >>> grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    >>> _ = grid.add_zeros("topographic__elevation", at="node")
    >>> h = grid.add_zeros("granular_flow__depth", at="node")
    >>> h[grid.core_nodes[grid.x_of_node[grid.core_nodes] == 2.0]] = 1.0
    >>> flow = ShallowGranularFlow(
    ...     grid, rheology="hydraulic", basal_friction_angle=20.0, reference_slope=30.0
    ... )
    >>> flow.run_one_step(0.5)
    >>> flow.elapsed_time
    0.5
    >>> round(flow.total_volume, 10)
    3.0
    >>> bool(grid.at_node["granular_flow__x_velocity"].max() > 0.5)
    True

    References
    ----------
    **Required Software Citation(s) Specific to this Component**

    None Listed
    """

    _name = "ShallowGranularFlow"

    _unit_agnostic = False

    _info = FIELDS

    def __init__(
        self,
        grid,
        *,
        rheology="savage_hutter",
        basal_friction="coulomb",
        reference_slope=None,
        density=2000.0,
        gravity=9.81,
        centripetal_friction=True,
        entrainment=None,
        options=None,
        **law_parameters,
    ):
        """
        Parameters
        ----------
        grid : RasterModelGrid
            The grid; needs ``topographic__elevation`` and
            ``granular_flow__depth`` at nodes.
        rheology : str or EarthPressure, optional
            Lateral stress closure: ``"savage_hutter"`` (active/passive earth
            pressure), ``"hydraulic"`` (K = 1), ``"hungr"`` (strain-dependent
            K), ``"mu_i"`` (Jop et al.'s mu(I), the seed paper's model), or an
            :class:`~landlab_granularflow.rheology.EarthPressure` instance.
        basal_friction : str or BasalFriction, optional
            Basal friction law: ``"coulomb"``, ``"voellmy"``,
            ``"pouliquen_forterre"``, ``"mu_i"`` (depth-averaged mu(I); these
            two default to glass beads), or a
            :class:`~landlab_granularflow.rheology.BasalFriction` instance.
        reference_slope : float or None, optional
            Inclination of the reference plane, degrees. ``None`` (default)
            runs on the DEM itself.
        density : float, optional
            Bulk density, kg/m^3 (for the pressure map).
        gravity : float, optional
            Gravitational acceleration, m/s^2.
        centripetal_friction : bool, optional
            Add the centripetal acceleration on curved beds to the normal
            stress that feeds friction (DEM mode).
        entrainment : str, Entrainment or None, optional
            Bed entrainment: None (default) erodes nothing; ``"hungr"``
            (McDougall & Hungr 2005, ``growth_rate``) or ``"shear_stress"``
            (``critical_shear_stress``, ``erosion_energy``), both with
            ``bed_density`` (kg/m^3, default ``density``), or an instance of
            :mod:`~landlab_granularflow.rheology.entrainment`. Erodes the
            ``soil__depth`` layer (m, vertical; required then) and lowers
            ``topographic__elevation`` as the flow runs (see
            :mod:`landlab_granularflow.bed_erosion`).
        options : NumericalOptions or dict, optional
            The numerical options (the Courant number, the film thickness,
            the arrival depth, the storage precision, ...): a
            :class:`~landlab_granularflow.options.NumericalOptions`, a dict
            of some of its fields, or None (default) for the defaults.
        **law_parameters
            Parameters of the laws selected by name, each passed on to every
            one of the two that declares it (see each law's
            ``declared_parameters``; laws given as instances take none).
            None leaves a parameter at the laws' default. The common ones
            are ``basal_friction_angle`` (delta, degrees: Coulomb and
            Voellmy friction, and the basal angle of the Savage-Hutter and
            Hungr closures), ``internal_friction_angle`` (phi, degrees) and
            ``voellmy_xi`` (m/s^2). A quantity given as one value per node,
            or as the name of a node field (read when the component is
            made), is a map.

        Raises
        ------
        ValueError
            If a parameter or an option is out of its range, or names a
            field the grid lacks; for a numerical option given as a keyword
            (it belongs in ``options``), a keyword that neither the component
            nor any law takes (a misspelt name), or a law parameter that
            neither selected law takes (an angle for the Pouliquen-Forterre
            law, say): each is refused by name, not silently left out.
        """
        super().__init__(grid)
        if not isinstance(grid, RasterModelGrid):
            raise ValueError(
                f"ShallowGranularFlow needs a RasterModelGrid (got {type(grid).__name__})"
            )
        for axis, spacing in (("dx", grid.dx), ("dy", grid.dy)):
            positive(spacing, f"the grid spacing {axis}")
        self._gravity = positive(gravity, "gravity")
        self._density = positive(density, "density")
        self._centripetal = bool(centripetal_friction)
        refuse_as_keywords(law_parameters)
        self._options = numerical_options(options)
        if reference_slope is not None:
            reference_slope = float(angle_in_degrees(reference_slope, "reference_slope"))
        elif self._options.hydrostatic_reconstruction:
            raise ValueError(
                "hydrostatic_reconstruction needs reference_slope: on a DEM the "
                "first-order bed step clips gravity on steep slopes"
            )
        self._reference_slope = reference_slope

        entrainment, law_parameters = build_entrainment(entrainment, law_parameters)
        self._earth_pressure, self._basal = _rheology.build_laws(
            rheology,
            basal_friction,
            _law_keywords(grid, law_parameters),
            shared={"gravity": self._gravity},
            known=[*own_keywords(), *entrainment_parameters()],
        )
        if entrainment is not None:
            entrainment = BedErosion(grid, entrainment, density=self._density)
        self._erosion = entrainment

        had_arrival = grid.has_field("granular_flow__arrival_time", at="node")
        self.initialize_output_fields()
        if not had_arrival:
            grid.at_node["granular_flow__arrival_time"].fill(np.nan)

        self._time = 0.0
        self._outflow = 0.0
        self._last_step = 0.0
        self._steps = 0
        self._mapped_reloads = 0  # the link's reloads the maps have taken in
        self._link = SolverLink(
            grid,
            self._earth_pressure,
            self._basal,
            gravity=self._gravity,
            reference_slope=self._reference_slope,
            centripetal_friction=self._centripetal,
            options=self._options,
            erosion=self._erosion,
        )
        self._peaks = HazardPeaks(
            *(grid.at_node[name] for name in PEAK_FIELDS),
            density=self._density,
            arrival_depth=self._options.arrival_depth,
            cell_area=grid.dx * grid.dy,
        )

    @property
    def elapsed_time(self):
        """Simulated time since the component was created, s."""
        return self._time

    @property
    def at_rest(self):
        """True once nothing moves: the last step left every velocity zero.

        Friction holds all the material: residual layers and the cells that
        static friction holds stay where they are (see
        :mod:`landlab_granularflow.solver.scheme`). Further calls of
        :meth:`run_one_step` only advance the clock, at no cost, until a
        driver changes the fields. False before the first step.

        Examples
        --------
        A pile on flat ground gentler than the friction angle spreads a
        little and stops:

        >>> import numpy as np
        >>> from landlab import RasterModelGrid
        >>> from landlab_granularflow import ShallowGranularFlow
        >>> grid = RasterModelGrid((12, 12), xy_spacing=1.0)
        >>> _ = grid.add_zeros("topographic__elevation", at="node")
        >>> h = grid.add_zeros("granular_flow__depth", at="node")
        >>> r = np.hypot(grid.x_of_node - 5.5, grid.y_of_node - 5.5)
        >>> h[:] = np.where(r < 4.0, 0.1 * (4.0 - r), 0.0)
        >>> flow = ShallowGranularFlow(grid, rheology="hydraulic", basal_friction_angle=30.0)
        >>> flow.at_rest
        False
        >>> flow.run_one_step(5.0)
        >>> flow.at_rest, bool(flow.came_to_rest < 5.0)
        (True, True)
        """
        return self._link.solver is not None and self._link.solver.at_rest

    @property
    def came_to_rest(self):
        """Simulated time from which nothing has moved, s (None while anything moves).

        The end of the first step after which every velocity was zero.
        """
        return self._link.solver.came_to_rest if self.at_rest else None

    @property
    def kinetic_energy(self):
        """Kinetic energy of all the material, ``sum rho H dA |U|^2 / 2``, J.

        ``U`` is the 3-D velocity along the bed and ``H dA`` a node's volume.
        Updated after every internal step; 0 before the first.
        """
        return self._peaks.kinetic_energy

    @property
    def momentum(self):
        """Quantity of movement, ``sum rho H dA |U|``, kg m/s (after every internal step).

        The magnitudes are summed, not the vectors: divided by the density
        it is ``sum h |u| dA`` (m^4/s), the quantity whose decay ends a
        MoT-Voellmy run.
        """
        return self._peaks.momentum

    @property
    def peak_kinetic_energy(self):
        """Largest :attr:`kinetic_energy` of the run so far, J (kept by a restart)."""
        return self._peaks.peak_kinetic_energy

    @property
    def peak_momentum(self):
        """Largest :attr:`momentum` of the run so far, kg m/s (kept by a restart)."""
        return self._peaks.peak_momentum

    def moving_material(self):
        """Volume (m^3) and largest 3-D speed (m/s) of the material still moving.

        A node moves where its velocity is not zero; friction holds the
        rest exactly. ``(0.0, 0.0)`` before the first step and at rest.
        """
        solver = self._link.solver
        return (0.0, 0.0) if solver is None else self._peaks.moving_material(solver)

    @property
    def earth_pressure_coefficients(self):
        """``(K_x, K_y)`` at nodes as the last stage used them (read-only arrays).

        Meaningful where there is material; None before the first step.
        """
        solver = self._link.solver
        return None if solver is None else solver.earth_pressure_coefficients

    @property
    def last_substep(self):
        """Length of the last internal time step, s."""
        return self._last_step

    @property
    def substeps(self):
        """Number of internal SSP-RK2 steps taken so far."""
        return self._steps

    @property
    def film_thickness(self):
        """Residual thickness, m: material no thicker holds still (None until set)."""
        return self._link.film_thickness

    @property
    def options(self):
        """The run's :class:`~landlab_granularflow.options.NumericalOptions`.

        The ``film_thickness`` as given; :attr:`film_thickness` is the one in use.
        """
        return self._options

    @property
    def earth_pressure(self):
        """The lateral stress closure in use."""
        return self._earth_pressure

    @property
    def basal_friction(self):
        """The basal friction law in use."""
        return self._basal

    @property
    def reference_slope(self):
        """Inclination of the reference plane, degrees, or None in DEM mode."""
        return self._reference_slope

    @property
    def parameters(self):
        """Every setting of the run, for metadata (rheology parameters included).

        A law's parameters are prefixed with ``rheology_`` or ``basal_``, unless
        the name begins with that word (``basal_friction_angle`` of the basal
        law, ``rheology_basal_friction_angle`` of the closure).
        """
        return {
            "rheology": getattr(self._earth_pressure, "name", type(self._earth_pressure).__name__),
            "basal_friction": getattr(self._basal, "name", type(self._basal).__name__),
            **law_entries(self._earth_pressure, self._basal, lambda law: law.parameters()),
            "reference_slope": self._reference_slope,
            "density": self._density,
            "cfl": self._options.cfl,
            "gravity": self._gravity,
            "pressure_form": self._options.pressure_form,
            "centripetal_friction": self._centripetal,
            "hydrostatic_reconstruction": self._options.hydrostatic_reconstruction,
            "dtype": self._options.dtype,
            "film_thickness": self._link.film_thickness,
            "arrival_depth": self._options.arrival_depth,
            **self._entrainment_metadata(),
        }

    @property
    def parameter_units(self):
        """Units of the :attr:`parameters` that are physical quantities, by the same names.

        Examples
        --------
        >>> from landlab import RasterModelGrid
        >>> grid = RasterModelGrid((4, 4))
        >>> _ = grid.add_zeros("topographic__elevation", at="node")
        >>> _ = grid.add_zeros("granular_flow__depth", at="node")
        >>> units = ShallowGranularFlow(grid, basal_friction="voellmy").parameter_units
        >>> units["basal_voellmy_xi"], units["rheology_internal_friction_angle"]
        ('m s-2', 'degree')
        """
        units = {
            **law_entries(self._earth_pressure, self._basal, lambda law: law.parameter_units()),
            **OWN_PARAMETER_UNITS,
            **OPTION_UNITS,
            **self._entrainment_metadata(units=True),
        }
        # In the order of the parameters, as a file's attribute_units lists them.
        return {name: units[name] for name in self.parameters if name in units}

    def calc_time_step(self):
        """Largest stable internal step for the current state, s (inf if dry)."""
        return self._link.prepare().stable_time_step()

    def run_one_step(self, dt, *, until=None):
        """Advance the flow by exactly ``dt`` seconds, or until ``until()`` holds.

        Internally the step is split into adaptive CFL sub-steps. The depth
        and velocity fields are read at the start (so a driver may change
        them between calls, and the DEM too) and written at the end. Finding
        such changes costs a pass over the whole grid; a loop that makes
        none can save it with the option ``driver_edits="none"`` (see
        :class:`~landlab_granularflow.options.NumericalOptions` and
        :meth:`fields_changed`).

        Parameters
        ----------
        dt : float
            Duration, s (>= 0).
        until : callable, optional
            Called with no arguments after every internal step, the
            component's clock, :attr:`kinetic_energy` and :attr:`momentum`
            then being those of the step's end; the call ends after the
            first step for which it returns True, :attr:`elapsed_time`
            reading that step's end (a stop criterion, see
            :class:`~landlab_granularflow.stopping.StopCriteria`).
        """
        dt = float(dt)
        if not math.isfinite(dt) or dt < 0.0:
            raise ValueError(f"dt must be a finite, non-negative number of seconds (got {dt!r})")
        solver = self._link.prepare()
        if self._link.reloads != self._mapped_reloads:
            # A state the maps have not seen (they take in every other at the
            # end of the step that made it).
            self._peaks.update(self._time, solver)
            self._mapped_reloads = self._link.reloads
        if dt == 0.0:
            return
        start = self._time
        ended = None
        if until is not None:

            def ended(time):
                self._time = time  # the criterion reads the clock of the step just taken
                return until()

        steps, outflow, last, elapsed = self._link.advance(dt, start, self._peaks, ended)
        self._time = start + dt if elapsed == dt else start + elapsed
        self._outflow += outflow
        self._last_step = last
        self._steps += steps
        self._link.store()

    def fields_changed(self):
        """Read the DEM and the flow's fields again at the next call.

        Needed only under ``options={"driver_edits": "none"}``, where a call
        compares part of the grid with what the solver holds and refuses a
        change it finds there
        (:class:`~landlab_granularflow.solver_link.FieldEditError`): a model
        loop that changes ``topographic__elevation`` or the flow's fields now
        and then (another component between events, a new release) calls
        this after each change. With the default ``"anywhere"`` every call
        reads them.
        """
        self._link.fields_changed()

    # -- restarts -----------------------------------------------------------

    def snapshot(self):
        """Everything a restart needs, exactly (see :mod:`landlab_granularflow.io.checkpoint`).

        Returns
        -------
        dict
            ``state``: the solver's arrays by name (the exact state, not the
            rounded fields); ``maps``: the hazard maps by field name;
            ``clock``: ``elapsed_time``, ``volume_outflow``,
            ``last_substep``, ``substeps``, ``film_thickness`` and
            ``came_to_rest`` (these two None while unset), and the totals
            :attr:`kinetic_energy`, :attr:`momentum` and their peaks; ``bed``: with
            entrainment the eroded bed (:meth:`BedErosion.snapshot`), else None. All copies.
        """
        return {
            "bed": self._bed_snapshot(),
            "state": self._link.prepare().checkpoint(),
            "maps": {name: self._grid.at_node[name].copy() for name in PEAK_FIELDS},
            "clock": {
                "elapsed_time": self._time,
                "volume_outflow": self._outflow,
                "last_substep": self._last_step,
                "substeps": self._steps,
                "film_thickness": self._link.film_thickness,
                "came_to_rest": self.came_to_rest,
                **self._peaks.totals(),
            },
        }

    def restore(self, snapshot):
        """Continue from a :meth:`snapshot` of a component made alike on this grid and DEM.

        The run then goes on exactly as if it had never stopped; the fields
        are overwritten with the snapshot's state and maps.
        """
        clock = snapshot["clock"]
        self._restore_bed(snapshot.get("bed"))  # first: the geometry is built from that bed
        for name in PEAK_FIELDS:
            self._grid.at_node[name][:] = snapshot["maps"][name]
        self._time = float(clock["elapsed_time"])
        self._outflow = float(clock["volume_outflow"])
        self._last_step = float(clock["last_substep"])
        self._steps = int(clock["substeps"])
        self._peaks.set_totals(clock)
        rest, film = (clock[name] for name in ("came_to_rest", "film_thickness"))
        self._link.restore(
            snapshot["state"],
            self._last_step,
            came_to_rest=None if rest is None else float(rest),
            film_thickness=None if film is None else float(film),
        )


def own_keywords():
    """The component's own keywords and their defaults (the laws' parameters aside).

    Examples
    --------
    >>> keywords = own_keywords()
    >>> keywords["rheology"].default, "basal_friction_angle" in keywords
    ('savage_hutter', False)
    """
    return {
        name: parameter
        for name, parameter in inspect.signature(ShallowGranularFlow).parameters.items()
        if parameter.kind is inspect.Parameter.KEYWORD_ONLY
    }


def _law_keywords(grid, law_parameters):
    """The keywords for the laws: None values of declared parameters left out, fields read.

    A declared quantity given as a string names a node field, and becomes
    a copy of it; a string for a setting (a closure's ``switch``, say) is
    the setting's value. Undeclared names stay, for the laws to refuse.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 3))
    >>> _ = grid.add_ones("friction", at="node")
    >>> keywords = _law_keywords(grid, {"basal_friction_angle": "friction", "voellmy_xi": None,
    ...                                 "switch": "divergence", "friction": None})
    >>> keywords["basal_friction_angle"][:3], keywords["switch"], sorted(keywords)
    (array([1., 1., 1.]), 'divergence', ['basal_friction_angle', 'friction', 'switch'])
    >>> _law_keywords(grid, {"voellmy_xi": "xi"})
    Traceback (most recent call last):
    ...
    ValueError: voellmy_xi: the grid has no field 'xi' at nodes (a string names a node field, ...)
    """
    declared = _rheology.declarations()
    return {
        name: _field_values(grid, declared[name], value) if name in declared else value
        for name, value in law_parameters.items()
        if value is not None or name not in declared
    }


def _field_values(grid, parameter, value):
    """``value`` of a declared ``parameter``; a copy of the node field it names if a string."""
    if not (isinstance(value, str) and parameter.is_quantity):
        return value
    if not grid.has_field(value, at="node"):
        raise ValueError(
            f"{parameter.name}: the grid has no field {value!r} at nodes (a string names a "
            f"node field, one value per node; the node fields are {sorted(grid.at_node)})"
        )
    return grid.at_node[value].copy()
