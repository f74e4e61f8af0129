"""Running hazard maps (peak depth, speed, pressure, momentum flux, arrival) and flow totals."""

from dataclasses import dataclass
from dataclasses import field

import numpy as np

from . import _kernels as kernels
from .erosion import moving_cells


@dataclass
class HazardPeaks:
    """Arrays of running maxima, and the flow's totals, updated after every solver step.

    Attributes
    ----------
    max_depth : ndarray of float
        Peak bed-normal depth ``h = c H``, m.
    max_speed : ndarray of float
        Peak 3-D speed ``|U|``, m/s.
    max_pressure : ndarray of float
        Peak dynamic pressure ``rho |U|^2``, Pa.
    max_momentum_flux : ndarray of float
        Peak ``h |U|^2``, m^3/s^2.
    arrival_time : ndarray of float
        First time the depth exceeded ``arrival_depth``, s; NaN before.
    density : float
        Bulk density, kg/m^3.
    arrival_depth : float
        Depth threshold of the arrival time, m; the speed, pressure and
        momentum-flux maps count only material deeper than this.
    cell_area : float
        Horizontal area of a cell, m^2: a node's volume is ``H`` times it.
    kinetic_energy : float
        ``sum rho V |U|^2 / 2`` over all the material as last updated, J
        (``V = H dA``, the volume of a node's material).
    momentum : float
        ``sum rho V |U|``, kg m/s: the magnitudes summed, not the vectors
        (MoT-Voellmy's quantity of movement ``sum h |u| dA`` times the density).
    peak_kinetic_energy, peak_momentum : float
        The largest of each since the maps were started.
    """

    max_depth: np.ndarray
    max_speed: np.ndarray
    max_pressure: np.ndarray
    max_momentum_flux: np.ndarray
    arrival_time: np.ndarray
    density: float
    arrival_depth: float
    cell_area: float = 1.0
    kinetic_energy: float = 0.0
    momentum: float = 0.0
    peak_kinetic_energy: float = 0.0
    peak_momentum: float = 0.0
    _rows: np.ndarray = field(default=None, repr=False)

    def update(self, time, solver):
        """Fold the solver's current state, at ``time`` (s), into the maps and the totals."""
        n_rows, n_cols = solver.shape
        if self._rows is None or self._rows.shape[1] != n_rows:
            self._rows = np.zeros((2, n_rows))
        else:
            # Rows outside the region hold no material.
            self._rows.fill(0.0)
        kernels.update_peaks(
            solver.segments,
            n_cols,
            time,
            solver.thickness,
            solver.u,
            solver.v,
            solver.terrain.table,
            solver.kind,
            self.density,
            self.arrival_depth,
            self.max_depth,
            self.max_speed,
            self.max_pressure,
            self.max_momentum_flux,
            self.arrival_time,
            self._rows[0],
            self._rows[1],
        )
        # np.sum of an array of fixed length adds in a fixed order: the
        # totals are the same whatever the region and the threads.
        mass = self.density * self.cell_area
        self.kinetic_energy = 0.5 * mass * float(np.sum(self._rows[0]))
        self.momentum = mass * float(np.sum(self._rows[1]))
        self.peak_kinetic_energy = max(self.peak_kinetic_energy, self.kinetic_energy)
        self.peak_momentum = max(self.peak_momentum, self.momentum)

    def moving_material(self, solver):
        """Volume (m^3) and largest 3-D speed (m/s) of the material that moves now.

        A node moves where its velocity is not zero: friction holds the rest
        (static cells and residual films have exactly zero velocity). The
        nodes are those :func:`.erosion.moving_cells` lists.
        """
        n_nodes = solver.thickness.size
        nodes = np.empty(n_nodes, dtype=np.intp)
        thickness, speed, cosine = (np.empty(n_nodes) for _ in range(3))
        rows = solver.terrain.rows
        count = moving_cells(
            solver.segments, solver.u, solver.v, solver.kind, rows[kernels.SLOPE_X],
            rows[kernels.SLOPE_Y], rows[kernels.COSINE], solver.thickness, nodes, thickness,
            speed, cosine,
        )  # fmt: skip
        if not count:
            return 0.0, 0.0
        return float(np.sum(thickness[:count]) * self.cell_area), float(speed[:count].max())

    def totals(self):
        """The totals and their peaks by name, for a snapshot (see :meth:`set_totals`)."""
        return {name: getattr(self, name) for name in TOTALS}

    def set_totals(self, totals):
        """Set the totals and their peaks from :meth:`totals` of the same run."""
        for name in TOTALS:
            setattr(self, name, float(totals[name]))


#: The totals of :class:`HazardPeaks` that a restart keeps.
TOTALS = ("kinetic_energy", "momentum", "peak_kinetic_energy", "peak_momentum")

