"""The ``ShallowGranularFlow`` Landlab component.

A thin shell: it validates parameters, turns Landlab fields and node
statuses into plain arrays for the solver, and writes the results back into
the fields in place.
"""

import inspect
import math
import warnings

import numpy as np
from landlab import Component
from landlab import NodeStatus
from landlab import RasterModelGrid

from . import rheology as _rheology
from . import terrain as _terrain
from .field_sync import count_differences
from .field_sync import count_state_differences
from .field_sync import write_state
from .options import OPTION_UNITS
from .options import NumericalOptions
from .options import numerical_options
from .rheology.parameters import qualified_name
from .solver import ACTIVE
from .solver import LOOPED
from .solver import WALL
from .solver import FiniteVolumeSolver
from .solver import HazardPeaks
from .solver import NumericalInstabilityError
from .solver.region import every_node
from .validate import angle_in_degrees
from .validate import positive

#: Default film thickness as a fraction of the thickest release (m per m).
FILM_FRACTION = 5e-4
#: Film thickness used while the grid holds no material yet, m.
FALLBACK_FILM_THICKNESS = 1e-6
#: Lowest runaway speed limit, m/s (see ``_load_state``): thin films at
#: the sharp edges of a fresh release can flash past 100 m/s for a moment.
SPEED_FLOOR = 1000.0

#: The hazard maps, in the order of HazardPeaks.
PEAK_FIELDS = tuple(
    f"granular_flow__{name}"
    for name in ("max_depth", "max_speed", "max_pressure", "max_momentum_flux", "arrival_time")
)
#: Fields that carry the flow state between calls of ``run_one_step``.
STATE_FIELDS = ("granular_flow__depth", "granular_flow__x_velocity", "granular_flow__y_velocity")

#: Units of the component's own parameters that are quantities (the laws
#: and the options declare theirs).
OWN_PARAMETER_UNITS = {"reference_slope": "degree", "density": "kg m-3", "gravity": "m s-2"}


class ShallowGranularFlow(Component):
    r"""Simulate depth-averaged granular avalanches, landslides and debris flows.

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
    :attr:`volume_outflow`. Open boundary nodes hold no material.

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

    **Additional References**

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

    _name = "ShallowGranularFlow"

    _unit_agnostic = False

    _info = {
        "topographic__elevation": {
            "dtype": float,
            "intent": "in",
            "optional": False,
            "units": "m",
            "mapping": "node",
            "doc": "Land surface topographic elevation",
        },
        "granular_flow__depth": {
            "dtype": float,
            "intent": "inout",
            "optional": False,
            "units": "m",
            "mapping": "node",
            "doc": "Bed-normal thickness of the granular flow or deposit",
        },
        "granular_flow__x_velocity": {
            "dtype": float,
            "intent": "out",
            "optional": False,
            "units": "m/s",
            "mapping": "node",
            "doc": "Depth-averaged granular flow velocity, x component",
        },
        "granular_flow__y_velocity": {
            "dtype": float,
            "intent": "out",
            "optional": False,
            "units": "m/s",
            "mapping": "node",
            "doc": "Depth-averaged granular flow velocity, y component",
        },
        "granular_flow__max_depth": {
            "dtype": float,
            "intent": "out",
            "optional": False,
            "units": "m",
            "mapping": "node",
            "doc": "Peak bed-normal granular flow depth since the start of the run",
        },
        "granular_flow__max_speed": {
            "dtype": float,
            "intent": "out",
            "optional": False,
            "units": "m/s",
            "mapping": "node",
            "doc": "Peak granular flow speed since the start of the run",
        },
        "granular_flow__max_pressure": {
            "dtype": float,
            "intent": "out",
            "optional": False,
            "units": "Pa",
            "mapping": "node",
            "doc": "Peak dynamic pressure of the granular flow, density times speed squared",
        },
        "granular_flow__max_momentum_flux": {
            "dtype": float,
            "intent": "out",
            "optional": False,
            "units": "m3/s2",
            "mapping": "node",
            "doc": "Peak granular flow momentum flux, depth times speed squared",
        },
        "granular_flow__arrival_time": {
            "dtype": float,
            "intent": "out",
            "optional": False,
            "units": "s",
            "mapping": "node",
            "doc": "Time at which the granular flow depth first exceeded the arrival depth",
        },
    }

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
            K carried with the material), ``"mu_i"`` (K from Jop et al.'s
            mu(I) law, the seed paper's model), or an
            :class:`~landlab_granularflow.rheology.EarthPressure` instance
            (to set parameters beyond the keywords below).
        basal_friction : str or BasalFriction, optional
            Basal friction law: ``"coulomb"``, ``"voellmy"``,
            ``"pouliquen_forterre"``, ``"mu_i"`` (depth-averaged mu(I)), or a
            :class:`~landlab_granularflow.rheology.BasalFriction` instance.
            The Pouliquen-Forterre and mu(I) laws default to glass beads;
            their parameters (``zeta1``, ``grain_diameter``, ...) set others.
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
        options : NumericalOptions or dict, optional
            The numerical options (the Courant number, the film thickness,
            the arrival depth, the storage precision, ...): a
            :class:`~landlab_granularflow.options.NumericalOptions`, a dict
            of some of its fields, or None (default) for the defaults.
        **law_parameters
            Parameters of the laws selected by name, each passed on to every
            one of the two that declares it (see each law's
            ``declared_parameters``; laws given as instances take none).
            None leaves a parameter at the laws' default. A quantity may be
            given as the name of a node field, as Landlab components take
            fields: its values when the component is made are the map. The
            common ones:

            ``basal_friction_angle`` : float, array_like or str
                Bed friction angle delta, degrees; Coulomb and Voellmy
                ``mu = tan(delta)``, and the basal angle of the Savage-Hutter
                and Hungr closures. One value per node (or a field's name)
                gives a friction map. Default: the laws' own, 20 degrees.
            ``internal_friction_angle`` : float
                Internal friction angle phi, degrees (Savage-Hutter, Hungr);
                default 30.
            ``voellmy_xi`` : float, array_like or str
                Voellmy's turbulence coefficient xi, m/s^2 (one value per
                node, or a field's name, gives a map); default 1000.

        Raises
        ------
        ValueError
            If a parameter or an option is out of its range, if a numerical
            option is given as a keyword (it belongs in ``options``), if a
            keyword is neither the component's nor any law's (a misspelt
            name), if a law parameter names a field the grid does not have
            at nodes, or if a law
            parameter is given that neither selected law takes (an angle for
            the Pouliquen-Forterre law, say, or any of them with both laws
            given as instances): it is refused by name rather than silently
            left out.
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
        moved = sorted(set(law_parameters) & set(NumericalOptions.names()))
        if moved:
            raise ValueError(
                f"{', '.join(moved)}: a numerical option, not a keyword; pass it in options "
                f"(options={{{moved[0]!r}: ...}} or NumericalOptions({moved[0]}=...))"
            )
        self._options = numerical_options(options)
        if reference_slope is not None:
            reference_slope = float(angle_in_degrees(reference_slope, "reference_slope"))
        elif self._options.hydrostatic_reconstruction:
            raise ValueError(
                "hydrostatic_reconstruction needs reference_slope: on a DEM the "
                "first-order bed step clips gravity on steep slopes"
            )
        self._reference_slope = reference_slope
        # The film thickness changes once, at the first step, if not given.
        self._film = self._options.film_thickness

        declared = _rheology.declarations()
        given = {
            name: _field_values(grid, name, value) if name in declared else value
            for name, value in law_parameters.items()
            if value is not None or name not in declared
        }
        self._earth_pressure, self._basal = _rheology.build_laws(
            rheology,
            basal_friction,
            given,
            shared={"gravity": self._gravity},
            known=own_keywords(),
        )

        had_arrival = grid.has_field("granular_flow__arrival_time", at="node")
        self.initialize_output_fields()
        if not had_arrival:
            grid.at_node["granular_flow__arrival_time"].fill(np.nan)

        self._time = 0.0
        self._outflow = 0.0
        self._last_step = 0.0
        self._steps = 0
        self._geometry_key = None  # (bc_set_code, elevation) the geometry was built for
        self._solver = None
        # The fields hold what the solver last wrote; with _store_everything,
        # the next store writes every node (the state was loaded from them).
        self._synced = False
        self._store_everything = True
        self._peaks = HazardPeaks(
            *(grid.at_node[name] for name in PEAK_FIELDS),
            density=self._density,
            arrival_depth=self._options.arrival_depth,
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
        return self._solver is not None and self._solver.at_rest

    @property
    def came_to_rest(self):
        """Simulated time from which nothing has moved, s (None while anything moves).

        The end of the first step after which every velocity was zero.
        """
        return self._solver.came_to_rest if self.at_rest else None

    @property
    def total_volume(self):
        """Volume of material on the grid, m^3 (``sum h / cos(theta) dA``)."""
        return float(np.sum(self._vertical_thickness()[self._active_nodes()]) * self._cell_area)

    @property
    def vertical_thickness(self):
        """Thickness of material measured vertically, m (a new array).

        ``h / cos(theta)`` from ``granular_flow__depth``: what a deposit
        adds to ``topographic__elevation``.
        """
        return self._vertical_thickness()

    @property
    def earth_pressure_coefficients(self):
        """``(K_x, K_y)`` at nodes as the last stage used them (read-only arrays).

        Meaningful where there is material; None before the first step.
        """
        return None if self._solver is None else self._solver.earth_pressure_coefficients

    @property
    def volume_outflow(self):
        """Volume that has left through open boundaries, m^3."""
        return self._outflow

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
        return self._film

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
            **self._law_entries(lambda law: law.parameters()),
            "reference_slope": self._reference_slope,
            "density": self._density,
            "cfl": self._options.cfl,
            "gravity": self._gravity,
            "pressure_form": self._options.pressure_form,
            "centripetal_friction": self._centripetal,
            "hydrostatic_reconstruction": self._options.hydrostatic_reconstruction,
            "dtype": self._options.dtype,
            "film_thickness": self._film,
            "arrival_depth": self._options.arrival_depth,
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
            **self._law_entries(lambda law: law.parameter_units()),
            **OWN_PARAMETER_UNITS,
            **OPTION_UNITS,
        }
        # In the order of the parameters, as a file's attribute_units lists them.
        return {name: units[name] for name in self.parameters if name in units}

    def _law_entries(self, read):
        """``read(law)`` of both laws in one dict, each name with its law's prefix."""
        entries = {}
        for law, prefix in ((self._earth_pressure, "rheology"), (self._basal, "basal")):
            entries.update({qualified_name(prefix, k): v for k, v in read(law).items()})
        return entries

    def calc_time_step(self):
        """Largest stable internal step for the current state, s (inf if dry)."""
        self._prepare()
        return self._solver.stable_time_step()

    def run_one_step(self, dt):
        """Advance the flow by exactly ``dt`` seconds.

        Internally the step is split into adaptive CFL sub-steps. The depth
        and velocity fields are read at the start (so a driver may change
        them between calls) and written at the end.

        Parameters
        ----------
        dt : float
            Duration, s (>= 0).
        """
        dt = float(dt)
        if not math.isfinite(dt) or dt < 0.0:
            raise ValueError(f"dt must be a finite, non-negative number of seconds (got {dt!r})")
        self._prepare()
        self._peaks.update(self._time, self._solver)
        if dt == 0.0:
            return
        try:
            steps, outflow, last = self._solver.advance(
                dt, start_time=self._time, peaks=self._peaks
            )
        except NumericalInstabilityError as error:
            # The fields still hold the state at the start of the call; the
            # next call starts from them, not from the broken solver state.
            self._synced = False
            x, y = self._grid.x_of_node[error.node], self._grid.y_of_node[error.node]
            raise NumericalInstabilityError(
                f"{error} (x = {x:g} m, y = {y:g} m); the fields keep the state at "
                f"t = {self._time:g} s",
                error.time,
                error.node,
            ) from None
        self._time += dt
        self._outflow += outflow
        self._last_step = last
        self._steps += steps
        self._store_state()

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
            ``came_to_rest`` (the last two None while unset). All copies.
        """
        self._prepare()
        return {
            "state": self._solver.checkpoint(),
            "maps": {name: self._grid.at_node[name].copy() for name in PEAK_FIELDS},
            "clock": {
                "elapsed_time": self._time,
                "volume_outflow": self._outflow,
                "last_substep": self._last_step,
                "substeps": self._steps,
                "film_thickness": self._film,
                "came_to_rest": self.came_to_rest,
            },
        }

    def restore(self, snapshot):
        """Continue from a :meth:`snapshot` of a component made alike on this grid and DEM.

        The run then goes on exactly as if it had never stopped; the fields
        are overwritten with the snapshot's state and maps.
        """
        self._prepare()
        clock = snapshot["clock"]
        rest = clock["came_to_rest"]
        self._solver.restore(
            snapshot["state"],
            float(clock["last_substep"]),
            came_to_rest=None if rest is None else float(rest),
        )
        for name in PEAK_FIELDS:
            self._grid.at_node[name][:] = snapshot["maps"][name]
        self._time = float(clock["elapsed_time"])
        self._outflow = float(clock["volume_outflow"])
        self._last_step = float(clock["last_substep"])
        self._steps = int(clock["substeps"])
        if clock["film_thickness"] is not None:
            self._film = float(clock["film_thickness"])
            self._solver.film_thickness = self._film
        self._store_everything = True
        self._store_state()

    # -- fields <-> solver ------------------------------------------------

    @property
    def _cell_area(self):
        return float(self._grid.dx * self._grid.dy)

    def _active_nodes(self):
        return self._grid.status_at_node == NodeStatus.CORE

    def _vertical_thickness(self):
        depth = self._grid.at_node["granular_flow__depth"]
        if self._solver is None:
            return depth / self._cosine_of_bed()
        return depth / self._solver.terrain.cosine

    def _cosine_of_bed(self):
        return self._build_terrain(_terrain.node_kinds(self._grid)).cosine

    def _build_terrain(self, kind):
        grid = self._grid
        z = _terrain.periodic_bed(grid.at_node["topographic__elevation"].reshape(grid.shape), kind)
        if self._reference_slope is None:
            return _terrain.dem_terrain(z, kind, grid.dx, grid.dy, self._gravity)
        well_balanced = self._options.hydrostatic_reconstruction
        return _terrain.reference_plane_terrain(
            z, kind, grid.dx, grid.dy, self._gravity, self._reference_slope, well_balanced
        )

    def _prepare(self):
        """(Re)build geometry if the DEM or the statuses changed; load the state."""
        grid = self._grid
        z = grid.at_node["topographic__elevation"]
        seen = self._geometry_key
        if seen is None or seen[0] != grid.bc_set_code or count_differences(seen[1], z):
            kind = _terrain.node_kinds(grid)
            _check_at_nodes(
                z, np.isfinite(z) | (kind.ravel() == WALL), "topographic__elevation",
                "finite where the node is not closed (read_dem fills or closes NoData nodes)",
            )  # fmt: skip
            terrain = self._build_terrain(kind)
            if self._solver is None:
                self._solver = FiniteVolumeSolver(
                    kind,
                    (grid.dx, grid.dy),
                    terrain,
                    self._earth_pressure,
                    self._basal,
                    cfl=self._options.cfl,
                    film_thickness=self._film or FALLBACK_FILM_THICKNESS,
                    pressure_form=self._options.pressure_form,
                    hydrostatic_reconstruction=self._options.hydrostatic_reconstruction,
                    centripetal_friction=self._centripetal,
                    active_region=self._options.active_region,
                    dtype=np.dtype(self._options.dtype),
                )
            else:
                self._solver.set_geometry(kind, terrain)
            self._geometry_key = (grid.bc_set_code, z.copy())
            self._synced = False
            self._relief = self._drop_height(kind)
        self._load_state()

    def _drop_height(self, kind):
        """Largest fall (m) the terrain offers: the relief of the bed and, on a
        reference plane, the drop of the plane across the grid."""
        z = self._grid.at_node["topographic__elevation"].reshape(self._grid.shape)
        relief = float(np.ptp(z[kind != WALL])) if np.any(kind != WALL) else 0.0
        if self._reference_slope is not None:
            length = np.hypot(*(np.ptp(c) for c in (self._grid.x_of_node, self._grid.y_of_node)))
            relief += float(length * np.sin(np.radians(self._reference_slope)))
        return relief

    def _load_state(self):
        """Load depth and velocity into the solver unless they are as last written.

        The solver's vertical thickness is the exact state; converting
        ``h = c H`` back and forth every call would add round-off, so the
        fields are read again only when a driver has changed them.
        """
        grid = self._grid
        fields = [grid.at_node[name] for name in STATE_FIELDS]
        solver = self._solver
        if self._synced and not count_state_differences(
            solver.material_segments, *fields, solver.thickness, solver.terrain.cosine,
            solver.u, solver.v,
        ):  # fmt: skip
            return
        depth = fields[0]
        _check_at_nodes(
            depth, np.isfinite(depth) & (depth >= 0.0), STATE_FIELDS[0], "finite and >= 0 m"
        )
        for name, velocity in zip(STATE_FIELDS[1:], fields[1:], strict=True):
            _check_at_nodes(velocity, np.isfinite(velocity), name, "finite (m/s)")
        kind = self._solver.kind
        # Looped nodes show copies of the cells they stand for; they are not read.
        outside = (depth > 0.0) & (kind != ACTIVE) & (kind != LOOPED)
        if np.any(outside):
            lost = float(np.sum(depth[outside] / self._solver.terrain.cosine[outside]))
            warnings.warn(
                f"{np.count_nonzero(outside)} boundary node(s) hold material "
                f"({lost * self._cell_area:.6g} m3); boundary nodes carry no material, "
                "so it is removed",
                stacklevel=3,
            )
            depth[outside] = 0.0
        if self._film is None and depth.max() > 0.0:
            self._film = FILM_FRACTION * float(depth.max())
            self._solver.film_thickness = self._film
        # No flow can be faster than a fall through the whole relief: a wave
        # ten times that fast (and faster than the floor) is a runaway of
        # the numerics, not a transient of the thinnest films.
        fall = self._relief + float(depth.max())
        fall_speed = math.sqrt(2.0 * self._gravity * fall)
        self._solver.speed_limit = max(10.0 * fall_speed, SPEED_FLOOR)
        self._solver.set_state(depth / self._solver.terrain.cosine, fields[1], fields[2])
        self._store_everything = True

    def _store_state(self):
        """Write the state into the fields where the solver may have changed it."""
        solver = self._solver
        fields = [self._grid.at_node[name] for name in STATE_FIELDS]
        touched = solver.take_touched()
        if self._store_everything:
            touched = every_node(solver.thickness.size)
        write_state(touched, *fields, solver.thickness, solver.terrain.cosine, solver.u, solver.v)
        self._store_everything = False
        self._synced = True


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


def _field_values(grid, name, value):
    """The law parameter ``name`` with a field name (a string) replaced by a copy of the field.

    Only quantities can be maps; a string for a setting (a closure's
    ``switch``, say) is the setting's value.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 3))
    >>> _ = grid.add_ones("friction", at="node")
    >>> _field_values(grid, "basal_friction_angle", "friction")[:3]
    array([1., 1., 1.])
    >>> _field_values(grid, "switch", "divergence")
    'divergence'
    >>> _field_values(grid, "voellmy_xi", "xi")
    Traceback (most recent call last):
    ...
    ValueError: voellmy_xi: the grid has no field 'xi' at nodes (a string names a node field, ...)
    """
    if not (isinstance(value, str) and _rheology.declarations()[name].is_quantity):
        return value
    if not grid.has_field(value, at="node"):
        raise ValueError(
            f"{name}: the grid has no field {value!r} at nodes (a string names a node field, "
            f"one value per node; the node fields are {sorted(grid.at_node)})"
        )
    return grid.at_node[value].copy()


def _check_at_nodes(values, valid, name, requirement):
    """Raise a ValueError naming the first node where ``valid`` is False."""
    if not np.all(valid):
        node = int(np.flatnonzero(~valid)[0])
        count = int(np.count_nonzero(~valid))
        raise ValueError(
            f"{name} must be {requirement}: {count} node(s) are not, the first is node "
            f"{node} ({values[node]!r})"
        )
