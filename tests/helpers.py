"""Set-ups shared by the tests: channels, releases and diagnostics."""

import numpy as np
from landlab import NodeStatus
from landlab import RasterModelGrid

from landlab_granularflow.rheology import EarthPressure
from landlab_granularflow.rheology import keywords_of

G = 9.81


def channel(x_min, x_max, dx, rows=3, open_ends=True):
    """A 1-D channel along x: ``rows`` core rows between two walls.

    Returns a grid with zero ``topographic__elevation`` and
    ``granular_flow__depth``; the ends at ``x_min`` and ``x_max`` are open
    (or closed with ``open_ends=False``).
    """
    n_cols = int(round((x_max - x_min) / dx)) + 1
    grid = RasterModelGrid((rows + 2, n_cols), xy_spacing=dx, xy_of_lower_left=(x_min, 0.0))
    grid.set_closed_boundaries_at_grid_edges(not open_ends, True, not open_ends, True)
    grid.add_zeros("topographic__elevation", at="node")
    grid.add_zeros("granular_flow__depth", at="node")
    return grid


def centre_line(grid, name="granular_flow__depth"):
    """``(x, values)`` along the middle row of a grid."""
    row = grid.shape[0] // 2
    return grid.x_of_node.reshape(grid.shape)[row], grid.at_node[name].reshape(grid.shape)[row]


def set_core(grid, values):
    """Set the depth of the core nodes to ``values(x, y)`` (clipped at 0)."""
    core = grid.core_nodes
    depth = grid.at_node["granular_flow__depth"]
    depth[core] = np.maximum(values(grid.x_of_node[core], grid.y_of_node[core]), 0.0)
    return depth


def last_crossing(x, h, level):
    """Largest x at which the profile ``h`` crosses ``level`` (linear interpolation)."""
    last = np.nonzero(h >= level)[0][-1]
    x0, x1, h0, h1 = x[last], x[last + 1], h[last], h[last + 1]
    return x0 + (level - h0) * (x1 - x0) / (h1 - h0)


def centre_of_mass(grid, weight=None):
    """Volume-weighted mean (x, y) of the material on the grid."""
    w = grid.at_node["granular_flow__depth"] if weight is None else weight
    total = w.sum()
    return (w * grid.x_of_node).sum() / total, (w * grid.y_of_node).sum() / total


def second_moment_length(x, h, centre):
    """Half-length of a parabolic cap from its second moment: <(x-xc)^2> = L^2/5."""
    return np.sqrt(5.0 * np.sum(h * (x - centre) ** 2) / np.sum(h))


def run_to(flow, times):
    """Yield each time after advancing ``flow`` to it."""
    for t in times:
        flow.run_one_step(t - flow.elapsed_time)
        yield t


def periodic_channel(n_cols, dx, rows=3):
    """A channel along x that is periodic at its ends and walled at its sides.

    Returns a grid with zero ``topographic__elevation`` and
    ``granular_flow__depth``; the ends are looped (Landlab's periodic
    boundaries), so material leaving one end enters at the other.
    """
    grid = RasterModelGrid((rows + 2, n_cols), xy_spacing=dx)
    grid.set_status_at_node_on_edges(
        right=NodeStatus.LOOPED, left=NodeStatus.LOOPED, top=NodeStatus.CLOSED,
        bottom=NodeStatus.CLOSED,
    )  # fmt: skip
    grid.add_zeros("topographic__elevation", at="node")
    grid.add_zeros("granular_flow__depth", at="node")
    return grid


def closure(rheology, internal_friction_angle):
    """Keywords selecting ``rheology``, with the internal friction angle if it takes one.

    The component refuses a parameter that none of its laws takes; cases run
    with every closure give the angle to those that have one.
    """
    takes = "internal_friction_angle" in keywords_of(rheology, EarthPressure)
    angle = {"internal_friction_angle": internal_friction_angle} if takes else {}
    return {"rheology": rheology, **angle}
