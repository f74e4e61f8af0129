"""What the kernels read of the node kinds and the bed, derived once per geometry.

:meth:`.scheme.FiniteVolumeSolver.set_geometry` derives these arrays from
the node kinds and a :class:`~landlab_granularflow.terrain.Terrain`; the
time loop only reads them.
"""

import numpy as np

from . import _kernels as kernels
from .layout import node_table


def outflow_cells(kind):
    """Evolved cells next to an open node: the only cells whose faces carry material out.

    Parameters
    ----------
    kind : ndarray of int, shape (n_rows, n_cols)
        Node kinds.

    Returns
    -------
    nodes : ndarray of int
        The cells, in node order (see kernels._row_outflow).
    start : ndarray of int, shape (n_rows + 1,)
        Where each row's cells start in ``nodes``.

    Examples
    --------
    >>> kind = np.full((4, 4), kernels.WALL, dtype=np.int8)
    >>> kind[1:3, 1:3] = kernels.ACTIVE
    >>> kind[1, 0] = kernels.OPEN
    >>> nodes, start = outflow_cells(kind)
    >>> nodes.tolist(), start.tolist()
    ([5], [0, 0, 1, 1, 1])
    """
    n_rows, n_cols = kind.shape
    is_open = kind == kernels.OPEN
    near_open = np.zeros_like(is_open)
    near_open[1:-1, 1:-1] = (
        is_open[1:-1, :-2] | is_open[1:-1, 2:] | is_open[:-2, 1:-1] | is_open[2:, 1:-1]
    )
    nodes = np.flatnonzero((kind == kernels.ACTIVE) & near_open)
    return nodes, np.searchsorted(nodes, np.arange(n_rows + 1) * n_cols)


def driving_acceleration(terrain, kind):
    """The largest driving acceleration along the bed of the evolved cells, m/s^2.

    It bounds the step (see :meth:`.scheme.FiniteVolumeSolver._cfl_step`);
    0 where no cell is evolved.

    Parameters
    ----------
    terrain : Terrain
        Bed geometry.
    kind : ndarray of int, shape (n_nodes,)
        Node kinds, flat.
    """
    evolved = kind == kernels.ACTIVE
    driving = np.hypot(
        terrain.rows[kernels.GRAVITY_X][evolved], terrain.rows[kernels.GRAVITY_Y][evolved]
    )
    return float(driving.max()) if driving.size else 0.0


def sweep_terrain(terrain, dtype):
    """What the sweep reads of the terrain, in the storage precision.

    Parameters
    ----------
    terrain : Terrain
        Bed geometry (its own table in double precision).
    dtype : numpy dtype
        Storage of the solver's per-node arrays.

    Returns
    -------
    tuple of ndarray
        The terrain table (the terrain's own in double precision), then the
        bed elevation and the face gravity and metric arrays, in the order
        in which :func:`._kernels.sweep` takes them.
    """
    table = terrain.table
    if table.dtype != dtype:
        table = node_table(*terrain.rows.shape, dtype)
        table[:, : terrain.bed.size] = terrain.rows
    return (table,) + tuple(
        np.ascontiguousarray(values, dtype=dtype)
        for values in (
            terrain.bed, terrain.face_gravity_x, terrain.face_gravity_y, terrain.face_nu_x,
            terrain.face_nu_y,
        )
    )  # fmt: skip
