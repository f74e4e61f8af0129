"""Running hazard maps: peak depth, speed, pressure, momentum flux, arrival."""

from dataclasses import dataclass

import numpy as np

from . import _kernels as kernels


@dataclass
class HazardPeaks:
    """Arrays of running maxima, updated in place after every solver step.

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
    """

    max_depth: np.ndarray
    max_speed: np.ndarray
    max_pressure: np.ndarray
    max_momentum_flux: np.ndarray
    arrival_time: np.ndarray
    density: float
    arrival_depth: float

    def update(self, time, solver):
        """Fold the solver's current state, at ``time`` (s), into the maps."""
        kernels.update_peaks(
            solver.segments,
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
        )
