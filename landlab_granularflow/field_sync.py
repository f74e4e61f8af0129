"""Keeping the component's fields and the solver's state in step.

A call of :meth:`ShallowGranularFlow.run_one_step` reads the fields in case
a driver changed them and writes them back afterwards. On a large DEM with
a small flow these passes would cost more than the flow itself, so they are
numba kernels that read as few arrays as they can, allocate nothing, and
write back only the nodes the solver may have changed. Each comparison
covers a range of nodes (all of them, or one slab of the grid at a time,
see :class:`~landlab_granularflow.solver_link.SolverLink`) and the flow's
own nodes, given as segments.
"""

import numba as nb
import numpy as np

from .solver.region import segment_bounds

_PAR = {"cache": True, "nogil": True, "parallel": True}


@nb.njit(inline="always", cache=True, nogil=True)
def _differs(values, other, i):
    """True where two arrays differ at ``i`` (NaN equals NaN)."""
    a = values[i]
    b = other[i]
    return not ((a == b) | (np.isnan(a) & np.isnan(b)))


@nb.njit(inline="always", cache=True, nogil=True)
def _outside(i, first, stop):
    """True where node ``i`` lies outside the range ``[first, stop)``."""
    return (i < first) | (i >= stop)


@nb.njit(**_PAR)
def count_differences(first, stop, segments, values, other):
    """Number of nodes of ``[first, stop)`` and of ``segments`` at which two arrays differ.

    NaN equals NaN; a node in both is counted once.

    Examples
    --------
    >>> values, other = np.array([1.0, np.nan, 3.0, 4.0]), np.array([1.0, np.nan, 0.0, 0.0])
    >>> count_differences(0, 4, np.zeros((0, 2), dtype=np.intp), values, other)
    2
    >>> count_differences(0, 1, np.array([[2, 3]]), values, other)
    1
    """
    count = 0
    for i in nb.prange(first, stop):
        count += _differs(values, other, i)
    for k in nb.prange(segments.shape[0]):
        start, end = segment_bounds(segments, k)
        for i in range(start, end):
            count += _differs(values, other, i) & _outside(i, first, stop)
    return count


@nb.njit(inline="always", cache=True, nogil=True)
def _holds_material(depth, x_velocity, y_velocity, i):
    """True where a field holds something other than the dry state (or a NaN)."""
    return (depth[i] != 0.0) | (x_velocity[i] != 0.0) | (y_velocity[i] != 0.0)


@nb.njit(**_PAR)
def count_state_differences(
    first, stop, segments, depth, x_velocity, y_velocity, thickness, cosine, u, v
):  # fmt: skip
    """Number of nodes of ``[first, stop)`` and of ``segments`` whose fields
    differ from the state ``(c H, u, v)``.

    The caller vouches that the state is dry (zeros) outside ``segments``,
    disjoint node ranges (the solver's
    :attr:`~landlab_granularflow.solver.scheme.FiniteVolumeSolver.material_segments`).
    The fields are then compared with the state on the segments' nodes and
    with zero elsewhere: on a large DEM with a small flow that reads three
    arrays, not seven. Zero means that the fields hold there exactly what
    :func:`write_state` wrote from this state (a NaN in a field always
    counts as a difference).

    Examples
    --------
    >>> depth, u = np.array([0.5, 1.0, 0.0]), np.array([0.0, 2.0, 0.0])
    >>> state = np.array([1.0, 2.0, 0.0]), np.full(3, 0.5), u, u
    >>> count_state_differences(0, 3, np.array([[0, 2]]), depth, u, u, *state)
    0
    >>> depth[2] = 0.1  # outside the segments, where the state is dry
    >>> count_state_differences(0, 3, np.array([[0, 2]]), depth, u, u, *state)
    1
    >>> count_state_differences(0, 2, np.array([[0, 2]]), depth, u, u, *state)
    0
    """
    # Nodes of the range holding material, less those on the segments,
    # plus the segments' nodes that differ from the state.
    holding = 0
    for i in nb.prange(first, stop):
        holding += _holds_material(depth, x_velocity, y_velocity, i)
    count = 0
    for k in nb.prange(segments.shape[0]):
        start, end = segment_bounds(segments, k)
        for i in range(start, end):
            differs = (
                (depth[i] != thickness[i] * cosine[i])
                | (x_velocity[i] != u[i])
                | (y_velocity[i] != v[i])
            )
            scanned = not _outside(i, first, stop)
            count += differs - (scanned & _holds_material(depth, x_velocity, y_velocity, i))
    return holding + count


@nb.njit(**_PAR)
def write_state(segments, depth, x_velocity, y_velocity, thickness, cosine, u, v):
    """Write the state ``(c H, u, v)`` into the fields at the segments' nodes.

    Examples
    --------
    >>> depth, u = np.zeros(3), np.zeros(3)
    >>> write_state(np.array([[1, 3]]), depth, u, u, np.full(3, 2.0), np.full(3, 0.5),
    ...             np.zeros(3), np.zeros(3))
    >>> depth
    array([0., 1., 1.])
    """
    for k in nb.prange(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        for i in range(start, stop):
            depth[i] = thickness[i] * cosine[i]
            x_velocity[i] = u[i]
            y_velocity[i] = v[i]
