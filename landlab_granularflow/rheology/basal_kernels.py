"""The per-node arithmetic that the basal laws' kernels share.

Parameters of one value or one per node, the momentum factor of a new
speed, and the implicit step of a friction that saturates with the speed
(see :mod:`.basal` for the implicit step).
"""

import math

import numba as nb

from ..solver.region import segment_bounds

#: Options of the kernels' inlined per-node helpers.
JIT = {"cache": True, "nogil": True}
#: Options of the kernels, parallel over the segments of the active region.
PARALLEL_JIT = {"cache": True, "nogil": True, "parallel": True}


@nb.njit(inline="always", **JIT)
def value_at(values, i):
    """Node ``i``'s value of a parameter stored as one value or one per node."""
    return values[0] if values.size == 1 else values[i]


@nb.njit(**PARALLEL_JIT)
def fill_values(values, out, segments):
    """``out`` at the segments' nodes: a parameter of one value or one per node."""
    for k in nb.prange(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        for i in range(start, stop):
            out[i] = value_at(values, i)


@nb.njit(forceinline=True, **JIT)
def speed_ratio(new_speed, speed):
    """Momentum factor that takes ``speed`` to ``new_speed`` (0 at rest)."""
    return new_speed / speed if speed > 0.0 else 0.0


@nb.njit(forceinline=True, **JIT)
def saturating_speed(excess, rise, scale):
    """Speed ``U >= 0`` with ``U + rise U / (U + scale) = excess`` (``excess > 0``).

    The implicit step of a friction ``mu_a + Delta U / (U + scale)``, with
    ``excess = |U*| - dt N mu_a`` and ``rise = dt N Delta``: the positive
    root of ``U^2 + (scale + rise - excess) U - excess scale = 0``, in the
    form without cancellation. ``scale = 0`` gives ``max(excess - rise, 0)``.
    """
    b = scale + rise - excess
    root = math.sqrt(b * b + 4.0 * excess * scale)
    return 2.0 * excess * scale / (b + root) if b > 0.0 else 0.5 * (root - b)
