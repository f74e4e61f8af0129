"""Kernels of the per-step bed erosion: the moving cells, and the bed lowered under them.

:class:`~landlab_granularflow.bed_erosion.BedErosion` calls them after every
step of an :class:`~landlab_granularflow.solver.split.OperatorSplitSolver`,
with the entrainment law's rate computed in between:

1. :func:`moving_cells` lists the evolved cells of the active region that
   move, in node order, with what a law reads there (vertical thickness,
   3-D speed, cosine);
2. the law gives the rate at which the bed under each of them is lowered;
3. :func:`erode_bed` lowers the bed by the rate times the step, at most by
   the erodible layer, and gives the flow the eroded mass.

Each is one pass over the nodes it visits, where array expressions would
make a dozen temporaries of the region's size. The per-node arithmetic is
that of the array expressions written out (float64 whatever the solver's
storage, ``np.minimum`` for the cap, the same order of operations, no
``fastmath``), so the results are bitwise those of numpy on the gathered
nodes. The arrays they fill are the caller's: they allocate nothing.
"""

import math

import numba as nb
import numpy as np

from ._kernels import ACTIVE
from .region import segment_bounds

_JIT = {"cache": True, "nogil": True}


@nb.njit(**_JIT)
def moving_cells(segments, u, v, kind, slope_x, slope_y, cosine, thickness,
                 nodes, moving_thickness, speed, moving_cosine):  # fmt: skip
    """List the evolved cells of ``segments`` with a velocity; return how many.

    Parameters
    ----------
    segments : ndarray of int, shape (n_segments, 2)
        Node ranges ``[start, stop)`` of the active region.
    u, v : ndarray of float
        Horizontal velocity at nodes, m/s.
    kind : ndarray of int8
        Node kinds; only ``ACTIVE`` cells are listed.
    slope_x, slope_y, cosine : ndarray of float
        Bed slopes ``db/dx``, ``db/dy`` and the slope cosine at nodes.
    thickness : ndarray of float
        Vertical thickness at nodes, m.
    nodes : ndarray of intp
        Filled with the listed nodes, in node order.
    moving_thickness, speed, moving_cosine : ndarray of float64
        Filled with the thickness (m), the 3-D speed along the bed
        ``sqrt(u^2 + v^2 + w^2)``, ``w = u db/dx + v db/dy`` (m/s), and the
        cosine at the listed nodes.

    Returns
    -------
    int
        Number of nodes listed: the first entries of the output arrays.
    """
    count = 0
    for k in range(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        for node in range(start, stop):
            along_x, along_y = np.float64(u[node]), np.float64(v[node])
            if (along_x != 0.0 or along_y != 0.0) and kind[node] == ACTIVE:
                w = along_x * slope_x[node] + along_y * slope_y[node]
                nodes[count] = node
                moving_thickness[count] = thickness[node]
                speed[count] = math.sqrt(along_x * along_x + along_y * along_y + w * w)
                moving_cosine[count] = cosine[node]
                count += 1
    return count


@nb.njit(**_JIT)
def erode_bed(nodes, rate, dt, ratio, soil, thickness, bed, elevation, eroded, depth):
    """Lower the bed at ``nodes`` at ``rate`` for ``dt`` s; return how many nodes eroded.

    At each node the depth eroded is ``min(rate dt, soil)`` (m, vertical);
    where it is positive, the flow's ``thickness`` grows by ``depth ratio``
    (``ratio = rho_bed / rho_flow``), ``bed``, ``elevation`` and ``soil``
    are lowered by it and ``eroded`` grows by it, and the depth is written
    to the next entry of ``depth``, in the order of ``nodes``.

    Parameters
    ----------
    nodes : ndarray of intp
        Distinct nodes.
    rate : ndarray of float64
        Vertical erosion rate at each of them, m/s.
    dt : float
        The step, s.
    ratio : float
        Bed density over flow density.
    soil, thickness, bed, elevation, eroded : ndarray of float
        At-node arrays, m: the erodible layer, the flow's vertical
        thickness, the solver's bed, the DEM and the eroded depth, changed
        in place.
    depth : ndarray of float64
        Filled with the depths eroded, m.

    Returns
    -------
    int
        Number of nodes eroded: the first entries of ``depth``.
    """
    count = 0
    for k in range(nodes.shape[0]):
        node = nodes[k]
        lowered = np.minimum(rate[k] * dt, np.float64(soil[node]))
        if lowered > 0.0:
            thickness[node] += lowered * ratio
            bed[node] -= lowered
            elevation[node] -= lowered
            soil[node] -= lowered
            eroded[node] += lowered
            depth[count] = lowered
            count += 1
    return count
