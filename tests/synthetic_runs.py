"""Run datasets built by hand, in the layout the recorder writes, without running the solver.

The recorder makes the dataset of a component that has not moved (so its
variables, attributes and CRS are those of any run); the maps are then
overwritten with the values a test chooses.
"""

import math

import numpy as np
from landlab import RasterModelGrid

from landlab_granularflow import Recorder
from landlab_granularflow import ShallowGranularFlow

#: The CRS of the synthetic runs: Swiss LV95, metres.
CRS = "EPSG:2056"
#: Lower-left node of the synthetic grids, m (LV95-like coordinates).
ORIGIN = (2_600_000.0, 1_200_000.0)


def plane(shape, spacing, slope, origin=ORIGIN):
    """Elevation (rows south to north) of a plane falling to +x at ``slope`` degrees, m.

    The top edge (the first column) is at 1000 m.
    """
    x = origin[0] + spacing * np.arange(shape[1])
    return 1000.0 - math.tan(math.radians(slope)) * (x - origin[0]) + np.zeros(shape)


def synthetic_run(elevation, *, spacing=2.0, origin=ORIGIN, crs=CRS, release=None, **maps):
    """A run's dataset on a grid with ``elevation`` and the given maps.

    Parameters
    ----------
    elevation : ndarray, shape (n_rows, n_cols)
        Bed elevation, m, rows south to north.
    spacing : float or tuple of float
        Node spacing, m.
    origin : tuple of float
        Lower-left node, m.
    crs : str or None
        The run's CRS.
    release : ndarray of bool, optional
        Release nodes: 1 m deep in the first frame, arrival time 0 s
        (elsewhere NaN, unless ``arrival_time`` is given).
    **maps
        ``max_depth=...``, ``max_pressure=...``: arrays of the grid's shape;
        the maps not given are zero.
    """
    shape = np.shape(elevation)
    grid = RasterModelGrid(shape, xy_spacing=spacing, xy_of_lower_left=origin)
    grid.add_field("topographic__elevation", np.ravel(elevation).astype(float), at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node", units="m")
    if release is not None:
        depth[np.ravel(release)] = 1.0
    ds = Recorder(ShallowGranularFlow(grid), crs=crs).to_dataset()
    if release is not None and "arrival_time" not in maps:
        maps["arrival_time"] = np.where(release, 0.0, np.nan)
    for name, values in maps.items():
        ds[name].values[...] = values
    return ds
