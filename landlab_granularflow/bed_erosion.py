"""Bed entrainment while a flow runs: the erodible layer, lowered step by step.

A :class:`BedErosion` is what the component gives its solver (an
:class:`~landlab_granularflow.solver.split.OperatorSplitSolver`) to call after
every SSP-RK2 step, an operator split:

1. the entrainment law (:mod:`landlab_granularflow.rheology.entrainment`)
   gives the vertical rate at which the bed under each moving cell is
   lowered; over the step ``dt`` that is a vertical bed thickness ``dz``,
   never more than the erodible layer ``soil__depth`` still holds;
2. the flow gains ``dz rho_bed / rho_flow`` of vertical thickness (the mass
   of the eroded bed); its momentum ``q = H u`` is unchanged, so the eroded
   material joins at rest and the flow slows down;
3. ``topographic__elevation`` and ``soil__depth`` are lowered by ``dz`` and
   ``granular_flow__eroded_depth`` grows by it; so is the solver's own bed,
   the one whose free surface ``H + b`` the reconstruction reads, in place
   every step. Without that, the thickness the flow gains would raise its
   free surface by ``dz`` over a bed that had not moved, and the step in the
   surface at the edge of the eroded patch would push material like a
   spurious pressure gradient.

The slope-dependent geometry (cosines, gravity components, metric: the
:class:`~landlab_granularflow.terrain.Terrain`) is rebuilt from the lowered
DEM at the end of every ``run_one_step`` call in which anything was eroded
(:meth:`~landlab_granularflow.solver_link.SolverLink.advance`), keeping the
solver's vertical thickness and momentum exactly: that is how the component
already follows a driver that edits ``topographic__elevation`` between calls,
without the detour through the bed-normal depth field. Within one call the
slopes lag the eroded bed by less than a call's erosion, a small fraction of
the thickness of the flow, whose own slopes drive it.

:class:`MaterialBudget`, a part of the component, says how much material is
on the grid, how much left and how much the flow took from its bed, and lays
the material into the landscape (:meth:`MaterialBudget.deposit`).
"""

import numpy as np
from landlab import NodeStatus

from .rheology.entrainment import entrainment_entries
from .solver import erosion
from .solver import kernels

#: The erodible layer, m, measured vertically.
SOIL_FIELD = "soil__depth"
#: The cumulative eroded depth, m, measured vertically.
ERODED_FIELD = "granular_flow__eroded_depth"
#: The fields that erosion changes.
BED_FIELDS = ("topographic__elevation", SOIL_FIELD, ERODED_FIELD)
#: The flow's fields that :meth:`MaterialBudget.deposit` clears.
FLOW_FIELDS = ("granular_flow__depth", "granular_flow__x_velocity", "granular_flow__y_velocity")


def check_soil_depth(grid):
    """Raise ValueError unless ``soil__depth`` is a field, finite and >= 0 at core nodes."""
    if not grid.has_field(SOIL_FIELD, at="node"):
        raise ValueError(
            f"entrainment needs the erodible layer: the grid has no field {SOIL_FIELD!r} at "
            "nodes (m, measured vertically); add it, or leave entrainment=None"
        )
    soil = grid.at_node[SOIL_FIELD]
    bad = (grid.status_at_node == NodeStatus.CORE) & ~(np.isfinite(soil) & (soil >= 0.0))
    if np.any(bad):
        node = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"{SOIL_FIELD} must be finite and >= 0 m at core nodes: {np.count_nonzero(bad)} "
            f"node(s) are not, the first is node {node} ({soil[node]!r})"
        )


class BedErosion:
    """The entrainment step that a component's solver takes after each of its steps.

    Parameters
    ----------
    grid : RasterModelGrid
        The component's grid, with ``soil__depth`` (m, vertical).
    law : Entrainment
        The entrainment law.
    density : float
        Bulk density of the flow, kg/m^3; the bed's is the law's
        ``bed_density``, or this one if that is None.

    Attributes
    ----------
    volume : float
        Volume of flow that the bed has added, m^3 (the eroded bed volume
        times ``rho_bed / rho_flow``).
    changed : bool
        True if a step has eroded anything since the geometry was last
        rebuilt (the owner clears it).
    initial_elevation : ndarray of float
        ``topographic__elevation`` when the erosion was set up, m (a copy):
        the DEM that a checkpoint of the run names.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> from landlab_granularflow.rheology.entrainment import McDougallHungr
    >>> grid = RasterModelGrid((3, 3))
    >>> BedErosion(grid, McDougallHungr(), density=2000.0)
    Traceback (most recent call last):
    ...
    ValueError: entrainment needs the erodible layer: the grid has no field 'soil__depth' ...
    """

    def __init__(self, grid, law, *, density):
        check_soil_depth(grid)
        law.check_maps(grid.number_of_nodes)
        self._grid = grid
        self.law = law
        self.flow_density = float(density)
        self.bed_density = self.flow_density if law.bed_density is None else law.bed_density
        self._ratio = self.bed_density / self.flow_density
        self._cell_area = float(grid.dx * grid.dy)
        if not grid.has_field(ERODED_FIELD, at="node"):
            grid.add_zeros(ERODED_FIELD, at="node", units="m")
        self.initial_elevation = grid.at_node["topographic__elevation"].copy()
        # What the kernels of a step fill: the moving nodes, their thickness,
        # speed and cosine, and the depths eroded.
        n_nodes = grid.number_of_nodes
        self._nodes = np.empty(n_nodes, dtype=np.intp)
        self._moving = tuple(np.empty(n_nodes) for _ in range(4))
        self.volume = 0.0
        self.changed = False

    def snapshot(self):
        """The eroded bed, for a restart: ``fields`` (:data:`BED_FIELDS`, copies) and ``volume``."""
        fields = {name: self._grid.at_node[name].copy() for name in BED_FIELDS}
        return {"fields": fields, "volume": self.volume}

    def restore(self, bed):
        """Put the bed of a :meth:`snapshot` into the grid's fields, and its volume."""
        for name in BED_FIELDS:
            self._grid.at_node[name][:] = bed["fields"][name]
        self.volume = float(bed["volume"])
        self.changed = False

    def begin(self):
        """Check ``soil__depth`` and keep the bed as it is, for :meth:`undo`.

        Called at the start of each ``run_one_step`` call (a driver may have
        changed the layer in between).
        """
        check_soil_depth(self._grid)
        self._kept = self.snapshot()

    def undo(self):
        """Put the bed back as :meth:`begin` found it, after a call that broke down.

        The fields of the flow keep the state at the start of such a call;
        the bed goes back with them, so that mass stays conserved.
        """
        self.restore(self._kept)

    def __call__(self, solver, dt):
        """Erode the bed under the moving cells of ``solver`` for a step of ``dt`` s.

        The kernels of :mod:`landlab_granularflow.solver.erosion` list the
        moving cells and lower the bed; the law's rate (as float64) comes
        in between.
        """
        rows = solver.terrain.rows
        thickness, speed, cosine, depth = self._moving
        count = erosion.moving_cells(
            solver.segments, solver.u, solver.v, solver.kind, rows[kernels.SLOPE_X],
            rows[kernels.SLOPE_Y], rows[kernels.COSINE], solver.thickness, self._nodes,
            thickness, speed, cosine,
        )  # fmt: skip
        if not count:
            return
        nodes = self._nodes[:count]
        stress = (
            self.flow_density * solver.basal_drag(nodes, dt)
            if self.law.needs_shear_stress
            else None
        )
        rate = self.law.erosion_rate(
            thickness[:count], speed[:count], cosine[:count], stress, self.bed_density, nodes
        )
        fields = self._grid.at_node
        eroded = erosion.erode_bed(
            nodes, np.asarray(rate, dtype=float), float(dt), self._ratio, fields[SOIL_FIELD],
            solver.thickness, solver.bed, fields["topographic__elevation"], fields[ERODED_FIELD],
            depth,
        )  # fmt: skip
        if eroded:
            self.volume += float(np.sum(depth[:eroded])) * self._ratio * self._cell_area
            self.changed = True


class MaterialBudget:
    """The material of a :class:`~landlab_granularflow.ShallowGranularFlow`: volumes, deposit.

    A part of the component (it reads the component's grid, solver link,
    outflow and entrainment).
    """

    @property
    def total_volume(self):
        """Volume of material on the grid, m^3 (``sum h / cos(theta) dA``)."""
        core = self._grid.status_at_node == NodeStatus.CORE
        cell_area = float(self._grid.dx * self._grid.dy)
        return float(np.sum(self._link.vertical_thickness()[core]) * cell_area)

    @property
    def vertical_thickness(self):
        """Thickness of material measured vertically, m (a new array).

        ``h / cos(theta)`` from ``granular_flow__depth``: what a deposit
        adds to ``topographic__elevation``.
        """
        return self._link.vertical_thickness()

    @property
    def volume_outflow(self):
        """Volume that has left through open boundaries, m^3."""
        return self._outflow

    @property
    def entrainment(self):
        """The entrainment law in use, or None."""
        return None if self._erosion is None else self._erosion.law

    @property
    def entrained_volume(self):
        """Volume of flow that entrainment has added, m^3 (0.0 without entrainment).

        The eroded bed volume (``granular_flow__eroded_depth`` times the cell
        area, summed) times ``bed_density / density``.
        """
        return 0.0 if self._erosion is None else self._erosion.volume

    @property
    def initial_elevation(self):
        """``topographic__elevation`` when the component was made, m; None without entrainment.

        With entrainment the bed is lowered during the run; this is the DEM
        before any erosion (a copy), the one a checkpoint's DEM is checked
        against. Without, the flow leaves the bed as it is.
        """
        return None if self._erosion is None else self._erosion.initial_elevation.copy()

    @property
    def bed_density(self):
        """Bulk density of the bed, kg/m^3: the entrainment law's, else the flow's."""
        return self._density if self._erosion is None else self._erosion.bed_density

    def deposit(self):
        """Lay the material on the grid into the landscape and clear the flow.

        Each node's vertical thickness ``H``, as bed of the same mass
        (``H rho_flow / rho_bed``), is added to ``topographic__elevation``
        and, where the grid has it, to ``soil__depth``; the depth and
        velocity fields are set to zero. The hazard maps and
        ``granular_flow__eroded_depth`` stay. The next
        :meth:`run_one_step` finds the new surface (and no flow), so a
        model loop can run other components on it in between.

        Returns
        -------
        float
            Volume of bed laid down, m^3.

        Examples
        --------
        >>> from landlab import RasterModelGrid
        >>> from landlab_granularflow import ShallowGranularFlow
        >>> grid = RasterModelGrid((5, 5), xy_spacing=2.0)
        >>> z = grid.add_zeros("topographic__elevation", at="node")
        >>> h = grid.add_zeros("granular_flow__depth", at="node")
        >>> h[12] = 1.5
        >>> flow = ShallowGranularFlow(grid, basal_friction_angle=30.0)
        >>> flow.deposit()
        6.0
        >>> float(z[12]), float(h.max()), flow.total_volume
        (1.5, 0.0, 0.0)
        """
        grid = self._grid
        core = grid.status_at_node == NodeStatus.CORE
        layer = np.where(core, self._link.vertical_thickness(), 0.0)
        layer *= self._density / self.bed_density
        grid.at_node["topographic__elevation"][:] += layer
        if grid.has_field(SOIL_FIELD, at="node"):
            grid.at_node[SOIL_FIELD][:] += layer
        for name in FLOW_FIELDS:
            grid.at_node[name].fill(0.0)
        self._link.fields_changed()
        return float(np.sum(layer)) * float(grid.dx * grid.dy)

    def _bed_snapshot(self):
        """The eroded bed for :meth:`snapshot`, or None without entrainment."""
        return None if self._erosion is None else self._erosion.snapshot()

    def _restore_bed(self, bed):
        """Put the bed of a :meth:`snapshot` back (before the solver's state is restored)."""
        if (bed is None) != (self._erosion is None):
            raise ValueError(
                "cannot restore a snapshot of a run "
                f"{'without' if bed is None else 'with'} entrainment into a component "
                f"{'with' if bed is None else 'without'} it"
            )
        if bed is not None:
            self._erosion.restore(bed)

    def _entrainment_metadata(self, units=False):
        """The entrainment law's name and parameters for :attr:`parameters`, or their units.

        Empty without entrainment, so that the metadata of a run without it
        stay as they were. The bed density is the one in use.
        """
        law = self.entrainment
        if law is None:
            return {}
        if units:
            return entrainment_entries(law, lambda law: law.parameter_units())
        return {
            "entrainment": getattr(law, "name", type(law).__name__),
            **entrainment_entries(law, lambda law: law.parameters()),
            "entrainment_bed_density": self.bed_density,
        }
