"""Where the material that leaves the grid goes: the outflow split among the open nodes.

:attr:`ShallowGranularFlow.volume_outflow` is the exact volume (m^3) that
has left through open boundary nodes, one number for the whole grid. An
:class:`OutflowTracker` splits it among the open nodes that received it,
from what the component shows between its steps: an open node takes the
state of the cell next to it while the flow leaves, so the volume flux
into it is ``H max(u_n, 0) L`` (vertical thickness ``H``, velocity ``u_n``
towards the open node, face length ``L``). The tracker samples these rates
whenever it is updated and shares each increment of ``volume_outflow`` in
proportion to the mean of the rates at the two ends of the interval; where
neither end saw material leave (a flow that crossed the edge between two
samples), the increment is shared by where the flow reached the edge, the
peak depth times the peak speed of the cells next to open nodes. The sum
over the nodes is ``volume_outflow``; how it is shared is as good as the
sampling is fine (the runner samples at every output frame).

:func:`outflow_by_edge` sums the split by side of the grid and NoData
cells, :func:`outflow_exits` groups it into exits with their position.
"""

import numpy as np
from landlab import NodeStatus
from scipy import ndimage

#: The sides of the grid's perimeter, and the open nodes inside it (the
#: NoData cells of a DEM read with ``nodata="open"``), as
#: :func:`outflow_by_edge` names them.
EDGES = ("south", "north", "west", "east", "nodata")
#: Node arrays of a RasterModelGrid that hold each side of the perimeter.
_EDGE_NODES = {
    "south": "nodes_at_bottom_edge",
    "north": "nodes_at_top_edge",
    "west": "nodes_at_left_edge",
    "east": "nodes_at_right_edge",
}


class OutflowTracker:
    """Split the volume that leaves the grid among the open nodes it leaves through.

    Parameters
    ----------
    flow : ShallowGranularFlow
        The component. Volume that left before the tracker was made (a
        resumed run) is shared by where the flow reached the edge.

    Attributes
    ----------
    at_node : ndarray of float, shape (n_nodes,)
        Volume that left into each open node, m^3 (0 elsewhere).

    Examples
    --------
    A pile on a plane tilted down to the east leaves through the east side:

    >>> from landlab import RasterModelGrid
    >>> from landlab_granularflow import ShallowGranularFlow
    >>> grid = RasterModelGrid((5, 8))
    >>> grid.set_closed_boundaries_at_grid_edges(False, True, True, True)
    >>> _ = grid.add_field("topographic__elevation", -grid.x_of_node, at="node")
    >>> h = grid.add_zeros("granular_flow__depth", at="node")
    >>> h[grid.core_nodes] = 0.5
    >>> flow = ShallowGranularFlow(grid, basal_friction_angle=10.0)
    >>> tracker = OutflowTracker(flow)
    >>> for _ in range(10):
    ...     flow.run_one_step(0.5)
    ...     tracker.update()
    >>> bool(flow.volume_outflow > 0.0)
    True
    >>> edges = outflow_by_edge(grid, tracker.at_node)
    >>> bool(np.isclose(edges["east"], flow.volume_outflow, rtol=1e-12, atol=0.0))
    True
    """

    def __init__(self, flow):
        self._flow = flow
        self._rates = leaving_rates(flow)
        self._counted = flow.volume_outflow
        self.at_node = _shared(self._counted, reach_at_edges(flow))

    def update(self):
        """Share the volume that left since the last update; sample the rates anew."""
        flow = self._flow
        rates = leaving_rates(flow)
        added = flow.volume_outflow - self._counted
        if added > 0.0:
            weights = 0.5 * (self._rates + rates)
            if not weights.any():
                weights = reach_at_edges(flow)
            self.at_node += _shared(added, weights)
        self._rates = rates
        self._counted = flow.volume_outflow


def leaving_rates(flow):
    """Volume flux into each open node from the cells next to it, m^3/s.

    ``H max(u_n, 0) L`` summed over the faces between an evolved cell and
    the open node (``H`` the vertical thickness, ``u_n`` the velocity
    towards the node, ``L`` the face length); 0 at other nodes.
    """
    grid = flow.grid
    thickness = flow.vertical_thickness
    u = grid.at_node["granular_flow__x_velocity"]
    v = grid.at_node["granular_flow__y_velocity"]
    return _into_open_nodes(
        grid,
        {
            (0, 1): thickness * np.maximum(u, 0.0) * grid.dy,
            (0, -1): thickness * np.maximum(-u, 0.0) * grid.dy,
            (1, 0): thickness * np.maximum(v, 0.0) * grid.dx,
            (-1, 0): thickness * np.maximum(-v, 0.0) * grid.dx,
        },
    )


def reach_at_edges(flow):
    """Peak depth times peak speed of the cells next to each open node, summed, m^2/s."""
    grid = flow.grid
    reach = grid.at_node["granular_flow__max_depth"] * grid.at_node["granular_flow__max_speed"]
    return _into_open_nodes(grid, dict.fromkeys([(0, 1), (0, -1), (1, 0), (-1, 0)], reach))


def _into_open_nodes(grid, sent):
    """Sum at each open node what the core cells next to it send its way.

    ``sent`` maps a step ``(rows, columns)`` to a node array: what each core
    node sends to its neighbour at that step.
    """
    core = (grid.status_at_node == NodeStatus.CORE).reshape(grid.shape)
    received = np.zeros(grid.shape)
    for step, values in sent.items():
        # Core nodes are never on the perimeter: what np.roll wraps around is 0.
        received += np.roll(np.where(core, values.reshape(grid.shape), 0.0), step, axis=(0, 1))
    return np.where(open_nodes(grid), received.ravel(), 0.0)


def open_nodes(grid):
    """The open boundary nodes (fixed value or fixed gradient), a node mask.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 3))
    >>> grid.status_at_node[0] = grid.BC_NODE_IS_CLOSED
    >>> open_nodes(grid).astype(int).tolist()
    [0, 1, 1, 1, 0, 1, 1, 1, 1]
    """
    status = grid.status_at_node
    return (status == NodeStatus.FIXED_VALUE) | (status == NodeStatus.FIXED_GRADIENT)


def _shared(volume, weights):
    """``volume`` split in proportion to ``weights`` (zeros if there is nothing to share)."""
    total = weights.sum()
    if volume <= 0.0 or total <= 0.0:
        return np.zeros_like(weights)
    return volume * weights / total


def outflow_by_edge(grid, at_node):
    """The outflow of each side of the grid and of the NoData cells, m^3.

    Parameters
    ----------
    grid : RasterModelGrid
        The grid.
    at_node : ndarray of float, shape (n_nodes,)
        Volume that left into each open node, m^3 (:attr:`OutflowTracker.at_node`).

    Returns
    -------
    dict
        Volume per key of :data:`EDGES`: the perimeter's sides (a corner
        node counts for both of its sides, but no flow reaches a corner) and
        ``"nodata"``, the open nodes inside the perimeter.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((4, 5))
    >>> at_node = np.zeros(grid.number_of_nodes)
    >>> at_node[[2, 9]] = 3.0, 1.5
    >>> outflow_by_edge(grid, at_node)
    {'south': 3.0, 'north': 0.0, 'west': 0.0, 'east': 1.5, 'nodata': 0.0}
    """
    perimeter = np.zeros(grid.number_of_nodes, dtype=bool)
    by_edge = {}
    for edge, nodes in _EDGE_NODES.items():
        nodes = getattr(grid, nodes)
        perimeter[nodes] = True
        by_edge[edge] = float(at_node[nodes].sum())
    by_edge["nodata"] = float(at_node[~perimeter].sum())
    return by_edge


def outflow_exits(grid, at_node):
    """The places the outflow left through: groups of touching open nodes, largest first.

    ``grid`` and ``at_node`` (m^3 into each open node) are as for
    :func:`outflow_by_edge`.

    Returns
    -------
    list of dict
        One per group of open nodes that received outflow and touch each
        other (diagonally included): ``volume`` (m^3), ``x`` and ``y``
        (volume-weighted centre, m, grid coordinates) and ``nodes`` (how
        many), by decreasing volume.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((4, 5), xy_spacing=10.0)
    >>> at_node = np.zeros(grid.number_of_nodes)
    >>> at_node[[1, 2, 14]] = 1.0, 3.0, 2.0
    >>> [(e["volume"], e["x"], e["y"], e["nodes"]) for e in outflow_exits(grid, at_node)]
    [(4.0, 17.5, 0.0, 2), (2.0, 40.0, 20.0, 1)]
    """
    labels, count = ndimage.label((at_node > 0.0).reshape(grid.shape), structure=np.ones((3, 3)))
    labels = labels.ravel()
    exits = []
    for label in range(1, count + 1):
        nodes = labels == label
        volume = at_node[nodes]
        exits.append(
            {
                "volume": float(volume.sum()),
                "x": float(np.average(grid.x_of_node[nodes], weights=volume)),
                "y": float(np.average(grid.y_of_node[nodes], weights=volume)),
                "nodes": int(np.count_nonzero(nodes)),
            }
        )
    return sorted(exits, key=lambda exit_: -exit_["volume"])
