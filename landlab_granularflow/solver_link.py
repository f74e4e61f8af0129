"""The solver of a component's grid, built from its fields and kept in step with them.

:class:`SolverLink` is the part of
:class:`~landlab_granularflow.ShallowGranularFlow` that turns Landlab fields
and node statuses into the solver's arrays: it (re)builds the geometry when
the DEM or the node statuses change, loads depth and velocity when a driver
has changed them, and writes the solver's state back into the fields (with
the kernels of :mod:`landlab_granularflow.field_sync`).

Finding a driver's edits means comparing the fields with the solver, and
nothing short of reading every node finds an edit anywhere: on a 4000 x 4000
DEM that is some 20 ms a call, several times the step of a small flow. The
option ``driver_edits="none"`` trades it for a promise: each call compares
the flow's region and one slab of :data:`SLAB_NODES` nodes or more (as many
as the region holds), the next slab at the next call, and a change found
there is an error, not a state to take up, since the calls before it did not
see it.
"""

import math
import warnings

import numpy as np

from . import terrain as _terrain
from .field_sync import count_differences
from .field_sync import count_state_differences
from .field_sync import write_state
from .solver import ACTIVE
from .solver import LOOPED
from .solver import WALL
from .solver import FiniteVolumeSolver
from .solver import NumericalInstabilityError
from .solver.region import every_node
from .solver.split import OperatorSplitSolver

#: Default film thickness as a fraction of the thickest release (m per m).
FILM_FRACTION = 5e-4
#: Film thickness used while the grid holds no material yet, m.
FALLBACK_FILM_THICKNESS = 1e-6
#: Lowest runaway speed limit, m/s (see ``SolverLink._load_state``): thin films
#: at the sharp edges of a fresh release can flash past 100 m/s for a moment.
SPEED_FLOOR = 1000.0
#: Fewest nodes beyond the flow's region that a call compares with the
#: solver under ``driver_edits="none"``.
SLAB_NODES = 1024
#: No segments: a comparison of a range of nodes only.
NO_SEGMENTS = np.zeros((0, 2), dtype=np.intp)
#: Fields that carry the flow state between calls of ``run_one_step``.
STATE_FIELDS = ("granular_flow__depth", "granular_flow__x_velocity", "granular_flow__y_velocity")


class FieldEditError(RuntimeError):
    """A driver changed a field between calls of ``run_one_step`` that it had
    promised to leave alone (the option ``driver_edits="none"``)."""


class SolverLink:
    """The solver of ``grid``, made at the first :meth:`prepare`.

    Parameters
    ----------
    grid : RasterModelGrid
        The component's grid.
    earth_pressure, basal : EarthPressure, BasalFriction
        The laws.
    gravity : float
        Gravitational acceleration, m/s^2.
    reference_slope : float or None
        Inclination of the reference plane, degrees; None on the DEM itself.
    centripetal_friction : bool
        Curvature adds to the normal stress that feeds friction.
    options : NumericalOptions
        The numerical options.
    erosion : BedErosion, optional
        Bed entrainment: the solver calls it after every step (an
        :class:`~landlab_granularflow.solver.split.OperatorSplitSolver`), and
        the geometry follows the eroded bed after every :meth:`advance`.
        None (default): a plain solver, and the bed stays as it is.

    Attributes
    ----------
    solver : FiniteVolumeSolver or None
        None before the first :meth:`prepare`.
    film_thickness : float or None
        Residual thickness in use, m: the option's, or set from the thickest
        material at the first :meth:`prepare` that finds some.
    reloads : int
        How many times the state as the fields show it has changed other than
        by a step: loaded from the fields (at the first :meth:`prepare`, and
        after a driver's edit), or seen through a geometry rebuilt on the
        eroded bed (new cosines, so new depths).
    """

    def __init__(
        self, grid, earth_pressure, basal, *, gravity, reference_slope, centripetal_friction,
        options, erosion=None,
    ):  # fmt: skip
        self._grid = grid
        self._earth_pressure = earth_pressure
        self._basal = basal
        self._gravity = gravity
        self._reference_slope = reference_slope
        self._centripetal = centripetal_friction
        self._options = options
        self._erosion = erosion
        self._well_balanced = options.hydrostatic_reconstruction
        self.film_thickness = options.film_thickness
        self.solver = None
        self.reloads = 0
        self._geometry_key = None  # (bc_set_code, elevation) the geometry was built for
        # The fields hold what the solver last wrote; with _store_everything,
        # the next store writes every node (the state was loaded from them).
        self._synced = False
        self._store_everything = True
        self._relief = 0.0
        self._slab_start = 0  # of the slab the next call compares (driver_edits "none")

    def fields_changed(self):
        """Compare every node of the fields with the solver at the next :meth:`prepare`."""
        self._synced = False

    def advance(self, dt, time, peaks, until=None):
        """Advance the prepared solver by ``dt`` s from ``time`` s, or until ``until()`` holds.

        Returns the solver's ``(steps, outflow, last, elapsed)`` (see
        :meth:`.solver.scheme.FiniteVolumeSolver.advance`).

        Raises
        ------
        NumericalInstabilityError
            If the run breaks down; the message says where, and the fields
            keep the state at ``time``.
        """
        if self._erosion is not None:
            self._erosion.begin()
        try:
            steps, outflow, last, elapsed = self.solver.advance(
                dt, start_time=time, peaks=peaks, until=until
            )
        except NumericalInstabilityError as error:
            # The fields still hold the state at the start of the call; the
            # next call starts from them, not from the broken solver state.
            self._synced = False
            if self._erosion is not None:
                # And from the bed of that time, in the geometry too.
                self._erosion.undo()
                self._geometry_key = None
            x, y = self._grid.x_of_node[error.node], self._grid.y_of_node[error.node]
            raise NumericalInstabilityError(
                f"{error} (x = {x:g} m, y = {y:g} m); the fields keep the state at t = {time:g} s",
                error.time,
                error.node,
            ) from None
        if self._erosion is not None and self._erosion.changed:
            self._follow_bed(last)
        return steps, outflow, last, elapsed

    def _follow_bed(self, last_step):
        """Rebuild the geometry from the eroded DEM, keeping the solver's state exactly.

        The vertical thickness is what mass conservation keeps: read back
        through the bed-normal depth field with the new cosines, it would
        change wherever the slope did.
        """
        solver = self.solver
        state, came_to_rest = solver.checkpoint(), solver.came_to_rest
        kind = _terrain.node_kinds(self._grid)
        solver.set_geometry(kind, self._build_terrain(kind))
        solver.restore(state, last_step, came_to_rest=came_to_rest)
        self._remember_geometry(kind)
        self.reloads += 1
        self._store_everything = True
        self._erosion.changed = False

    def restore(self, state, last_step, came_to_rest, film_thickness):
        """Bring the solver back to a checkpoint of its state and write it into the fields.

        ``state``, ``last_step`` and ``came_to_rest`` as
        :meth:`FiniteVolumeSolver.restore
        <landlab_granularflow.solver.FiniteVolumeSolver.restore>` takes them;
        ``film_thickness`` (m) is the residual thickness then in use, or None
        if none was set yet. The component may have written the bed of the
        checkpoint into the fields first: they are read in full.
        """
        self.fields_changed()
        solver = self.prepare()
        solver.restore(state, last_step, came_to_rest=came_to_rest)
        if film_thickness is not None:
            self.film_thickness = film_thickness
            solver.film_thickness = film_thickness
        self.store(everything=True)

    def vertical_thickness(self):
        """``h / cos(theta)`` from ``granular_flow__depth``, m (a new array)."""
        depth = self._grid.at_node["granular_flow__depth"]
        if self.solver is None:
            return depth / self._cosine_of_bed()
        return depth / self.solver.terrain.cosine

    def _cosine_of_bed(self):
        return self._build_terrain(_terrain.node_kinds(self._grid)).cosine

    def _build_terrain(self, kind):
        grid = self._grid
        z = _terrain.periodic_bed(grid.at_node["topographic__elevation"].reshape(grid.shape), kind)
        if self._reference_slope is None:
            return _terrain.dem_terrain(z, kind, grid.dx, grid.dy, self._gravity)
        return _terrain.reference_plane_terrain(
            z, kind, grid.dx, grid.dy, self._gravity, self._reference_slope, self._well_balanced
        )

    def prepare(self):
        """The solver, geometry (re)built if the DEM or the statuses changed, state loaded."""
        grid = self._grid
        z = _node_field(grid, "topographic__elevation")
        seen = self._geometry_key
        first, stop, promised = self._compared_nodes()
        rebuild = seen is None or seen[0] != grid.bc_set_code
        near = self.solver.segments if promised else NO_SEGMENTS
        if not rebuild and count_differences(first, stop, near, seen[1], z):
            if promised:
                _refuse_edit(
                    grid, (first, stop, near),
                    [("topographic__elevation", z, lambda nodes: seen[1][nodes])],
                )  # fmt: skip
            rebuild = True
        if rebuild:
            kind = _terrain.node_kinds(grid)
            _check_at_nodes(
                z, np.isfinite(z) | (kind.ravel() == WALL), "topographic__elevation",
                "finite where the node is not closed (read_dem fills or closes NoData nodes)",
            )  # fmt: skip
            terrain = self._build_terrain(kind)
            if self.solver is None:
                # With entrainment, a solver that calls it after every step.
                split = {} if self._erosion is None else {"after_step": self._erosion}
                self.solver = (OperatorSplitSolver if split else FiniteVolumeSolver)(
                    kind,
                    (grid.dx, grid.dy),
                    terrain,
                    self._earth_pressure,
                    self._basal,
                    cfl=self._options.cfl,
                    film_thickness=self.film_thickness or FALLBACK_FILM_THICKNESS,
                    pressure_form=self._options.pressure_form,
                    hydrostatic_reconstruction=self._well_balanced,
                    centripetal_friction=self._centripetal,
                    active_region=self._options.active_region,
                    dtype=np.dtype(self._options.dtype),
                    **split,
                )
            else:
                self.solver.set_geometry(kind, terrain)
            self._remember_geometry(kind)
            self._synced = False
        self._load_state(first, stop, promised)
        return self.solver

    def _compared_nodes(self):
        """``(first, stop, promised)``: this call compares nodes ``[first, stop)``
        with the solver, and the flow's own if ``promised``.

        Every node; under ``driver_edits="none"``, once the fields hold what
        the solver wrote (``promised`` True), the next slab of the grid.
        """
        n_nodes = self._grid.number_of_nodes
        if self._options.driver_edits == "anywhere" or not self._synced:
            return 0, n_nodes, False
        first = self._slab_start
        stop = min(first + max(SLAB_NODES, self.solver.active_node_count), n_nodes)
        self._slab_start = 0 if stop == n_nodes else stop
        return first, stop, True

    def _remember_geometry(self, kind):
        """Note the DEM and statuses the solver's geometry was built for, and their relief."""
        z = self._grid.at_node["topographic__elevation"]
        self._geometry_key = (self._grid.bc_set_code, z.copy())
        self._relief = self._drop_height(kind)

    def _drop_height(self, kind):
        """Largest fall (m) the terrain offers: the relief of the bed and, on a
        reference plane, the drop of the plane across the grid."""
        z = self._grid.at_node["topographic__elevation"].reshape(self._grid.shape)
        relief = float(np.ptp(z[kind != WALL])) if np.any(kind != WALL) else 0.0
        if self._reference_slope is not None:
            length = np.hypot(*(np.ptp(c) for c in (self._grid.x_of_node, self._grid.y_of_node)))
            relief += float(length * np.sin(np.radians(self._reference_slope)))
        return relief

    def _load_state(self, first, stop, promised):
        """Load depth and velocity into the solver unless they are as last written.

        The solver's vertical thickness is the exact state; converting
        ``h = c H`` back and forth every call would add round-off, so the
        fields are read again only when a driver has changed them: at the
        nodes ``[first, stop)`` and the flow's. Under the ``promised``
        ``driver_edits="none"`` a change is refused.
        """
        grid = self._grid
        fields = [_node_field(grid, name) for name in STATE_FIELDS]
        solver = self.solver
        segments = solver.material_segments
        thickness, cosine = solver.thickness, solver.terrain.cosine
        if self._synced:
            if not count_state_differences(
                first, stop, segments, *fields, thickness, cosine, solver.u, solver.v
            ):
                return
            if promised:
                expected = (
                    lambda nodes: thickness[nodes] * cosine[nodes],
                    lambda nodes: solver.u[nodes],
                    lambda nodes: solver.v[nodes],
                )
                _refuse_edit(
                    grid,
                    (first, stop, segments),
                    list(zip(STATE_FIELDS, fields, expected, strict=True)),
                )
        depth = fields[0]
        _check_at_nodes(
            depth, np.isfinite(depth) & (depth >= 0.0), STATE_FIELDS[0], "finite and >= 0 m"
        )
        for name, velocity in zip(STATE_FIELDS[1:], fields[1:], strict=True):
            _check_at_nodes(velocity, np.isfinite(velocity), name, "finite (m/s)")
        kind = self.solver.kind
        # Looped nodes show copies of the cells they stand for; they are not read.
        outside = (depth > 0.0) & (kind != ACTIVE) & (kind != LOOPED)
        if np.any(outside):
            lost = float(np.sum(depth[outside] / self.solver.terrain.cosine[outside]))
            warnings.warn(
                f"{np.count_nonzero(outside)} boundary node(s) hold material "
                f"({lost * float(grid.dx * grid.dy):.6g} m3); boundary nodes carry no material, "
                "so it is removed",
                stacklevel=3,
            )
            depth[outside] = 0.0
        if self.film_thickness is None and depth.max() > 0.0:
            self.film_thickness = FILM_FRACTION * float(depth.max())
            self.solver.film_thickness = self.film_thickness
        # No flow can be faster than a fall through the whole relief: a wave
        # ten times that fast (and faster than the floor) is a runaway of
        # the numerics, not a transient of the thinnest films.
        fall = self._relief + float(depth.max())
        fall_speed = math.sqrt(2.0 * self._gravity * fall)
        self.solver.speed_limit = max(10.0 * fall_speed, SPEED_FLOOR)
        self.solver.set_state(depth / self.solver.terrain.cosine, fields[1], fields[2])
        self.reloads += 1
        self._store_everything = True

    def store(self, everything=False):
        """Write the state into the fields where the solver may have changed it (or everywhere)."""
        solver = self.solver
        fields = [_node_field(self._grid, name) for name in STATE_FIELDS]
        touched = solver.take_touched()
        if everything or self._store_everything:
            touched = every_node(solver.thickness.size)
        write_state(touched, *fields, solver.thickness, solver.terrain.cosine, solver.u, solver.v)
        self._store_everything = False
        self._synced = True


def _node_field(grid, name):
    """The array of a node field, as ``grid.at_node[name]`` (which builds an
    xarray DataArray first, a hundredth of a small flow's step, every time)."""
    return grid.at_node.dataset.variables[name].values


def _refuse_edit(grid, compared, fields):
    """Raise a FieldEditError naming the first node of ``compared`` at which a field
    was changed.

    ``compared`` is ``(first, stop, segments)``, nodes ``[first, stop)`` and
    those of the segments; ``fields`` lists ``(name, values, expected)``,
    ``expected(nodes)`` the values the solver wrote there.
    """
    first, stop, segments = compared
    nodes = np.concatenate([np.arange(first, stop), *(np.arange(*ends) for ends in segments)])
    for name, values, expected in fields:
        now, then = values[nodes], expected(nodes)
        changed = nodes[(now != then) & ~(np.isnan(now) & np.isnan(then))]
        if changed.size:
            node = int(changed.min())
            x, y = grid.x_of_node[node], grid.y_of_node[node]
            raise FieldEditError(
                f"{name} changed between calls of run_one_step at node {node} (x = {x:g} m, "
                f"y = {y:g} m, now {float(values[node]):g}), but the option driver_edits='none' "
                "promised no edits; with driver_edits='anywhere' (the default) every call "
                "takes up a driver's changes"
            )


def _check_at_nodes(values, valid, name, requirement):
    """Raise a ValueError naming the first node where ``valid`` is False."""
    if not np.all(valid):
        node = int(np.flatnonzero(~valid)[0])
        count = int(np.count_nonzero(~valid))
        raise ValueError(
            f"{name} must be {requirement}: {count} node(s) are not, the first is node "
            f"{node} ({values[node]!r})"
        )
