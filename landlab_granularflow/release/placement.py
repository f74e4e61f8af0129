"""Writing a release thickness onto the grid, in either thickness convention.

The functions of the other modules of :mod:`landlab_granularflow.release`
choose the nodes and the thickness; those here convert the thickness to the
bed-normal one, write it to ``granular_flow__depth`` and return the volume
(see the package's docstring for the conventions).
"""

import numpy as np
from landlab import NodeStatus

from .. import terrain as _terrain
from ..validate import angle_in_degrees

#: The values ``thickness_is`` accepts.
THICKNESS_CONVENTIONS = ("bed_normal", "vertical")
#: Name of the field the releases are written to (bed-normal thickness, m).
DEPTH_FIELD = "granular_flow__depth"


def slope_cosine(grid, *, reference_slope=None):
    """Cosine of the angle between the bed normal and the vertical, at nodes.

    Parameters
    ----------
    grid : RasterModelGrid
        Grid with ``topographic__elevation`` (m).
    reference_slope : float, optional
        Inclination of the reference plane, degrees; if given the result is
        ``cos(reference_slope)`` everywhere (the small bed above the plane
        is ignored).

    Returns
    -------
    ndarray of float, shape (n_nodes,)
        ``1 / sqrt(1 + |grad z|^2)``, computed as
        :class:`~landlab_granularflow.ShallowGranularFlow` computes it in DEM
        mode: central differences, one-sided next to closed nodes, which never
        enter a difference; looped boundary nodes stand for the cells on the
        opposite edge.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 4))
    >>> _ = grid.add_field("topographic__elevation", 0.75 * grid.y_of_node, at="node")
    >>> slope_cosine(grid).round(12).tolist()[:4]
    [0.8, 0.8, 0.8, 0.8]
    >>> round(float(slope_cosine(grid, reference_slope=60.0)[0]), 12)
    0.5
    """
    if reference_slope is not None:
        theta = np.radians(float(angle_in_degrees(reference_slope, "reference_slope")))
        return np.full(grid.number_of_nodes, np.cos(theta))
    kind = _terrain.node_kinds(grid)
    elevation = np.asarray(grid.at_node["topographic__elevation"], dtype=float)
    bed = _terrain.periodic_bed(elevation.reshape(grid.shape), kind)
    # The cosine does not depend on gravity; any positive value will do.
    return _terrain.dem_terrain(bed, kind, grid.dx, grid.dy, 1.0).cosine


def place_release(grid, thickness, *, thickness_is="bed_normal", add=False, reference_slope=None):
    """Write a release thickness into ``granular_flow__depth``; return its volume.

    Parameters
    ----------
    grid : RasterModelGrid
        Grid with ``topographic__elevation`` (m).
    thickness : float, str or array_like of float
        Thickness at nodes, m (>= 0): a number, the name of an at-node field
        or an array of shape ``(n_nodes,)`` or ``grid.shape`` (row 0 south).
        Only core nodes are released; other nodes may hold anything.
    thickness_is : {"bed_normal", "vertical"}, optional
        Whether ``thickness`` is measured normal to the bed (stored as is)
        or vertically (multiplied by :func:`slope_cosine`).
    add : bool, optional
        If True, add the release to the depth already on the grid;
        otherwise replace the whole field (nodes outside the release become 0).
    reference_slope : float, optional
        Inclination (degrees) of the reference plane when the component runs
        in reference-plane mode; None for DEM mode.

    Returns
    -------
    float
        Volume of this release, m^3: the vertical thickness times the
        horizontal cell area, summed over core nodes (in reference-plane
        mode, the bed-normal thickness times the cell area in the plane).

    Raises
    ------
    ValueError
        If ``thickness_is`` is not one of :data:`THICKNESS_CONVENTIONS`, or
        the thickness is negative, not finite or of the wrong size.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 4), xy_spacing=10.0)
    >>> _ = grid.add_zeros("topographic__elevation", at="node")
    >>> place_release(grid, 1.5)
    300.0
    >>> place_release(grid, 0.5, add=True)
    100.0
    >>> grid.at_node["granular_flow__depth"].reshape(grid.shape)[1].tolist()
    [0.0, 2.0, 2.0, 0.0]
    """
    if thickness_is not in THICKNESS_CONVENTIONS:
        raise ValueError(
            f"thickness_is must be one of {THICKNESS_CONVENTIONS} (got {thickness_is!r})"
        )
    core = grid.status_at_node == NodeStatus.CORE
    values = np.where(core, at_nodes(grid, thickness, "thickness"), 0.0)
    bad = ~(np.isfinite(values) & (values >= 0.0))
    if np.any(bad):
        node = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"thickness must be finite and >= 0 m at the released nodes "
            f"(node {node}: {float(values[node])!r})"
        )
    cosine = slope_cosine(grid, reference_slope=reference_slope)
    released = values * cosine if thickness_is == "vertical" else values
    if DEPTH_FIELD not in grid.at_node:
        grid.add_zeros(DEPTH_FIELD, at="node", units="m")
    depth = grid.at_node[DEPTH_FIELD]
    if add:
        depth += released
    else:
        depth[:] = released
    # The component's vertical thickness is h / cos(theta) in DEM mode, h on a reference plane.
    vertical = released[core] / cosine[core] if reference_slope is None else released[core]
    return float(np.sum(vertical) * grid.dx * grid.dy)


def release_where(grid, mask, thickness, thickness_is, add, reference_slope):
    """:func:`place_release` of ``thickness`` where the node mask ``mask`` is true."""
    values = np.where(mask, at_nodes(grid, thickness, "thickness"), 0.0)
    return place_release(
        grid, values, thickness_is=thickness_is, add=add, reference_slope=reference_slope
    )


def at_nodes(grid, value, what):
    """``value`` (number, at-node field name or node array) as a float node array (a copy)."""
    if isinstance(value, str):
        if value not in grid.at_node:
            raise ValueError(f"{what}: the grid has no at-node field {value!r}")
        value = grid.at_node[value]
    elif np.ndim(value) == 0:
        value = np.full(grid.number_of_nodes, value)
    elif np.shape(value) not in ((grid.number_of_nodes,), grid.shape):
        raise ValueError(
            f"{what} must be a number, an at-node field name or an array of shape "
            f"({grid.number_of_nodes},) or {grid.shape} (got shape {np.shape(value)})"
        )
    return np.array(value, dtype=float).ravel()
