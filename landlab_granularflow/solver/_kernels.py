"""Numba kernels of the finite-volume scheme.

Every array here is a flat view of a raster in Landlab's node order
(``node = row * n_cols + col``). A *face* is identified by the node on its
low side: x-face ``i`` lies between nodes ``i`` and ``i + 1``, y-face ``i``
between nodes ``i`` and ``i + n_cols``; face arrays (the face geometry of
the terrain) have one entry per node and the entries of the last column (x)
or last row (y) are unused.

Each kernel visits only the active region (see :mod:`.region`): the sweep
its tiles (a band of rows and a span of columns each), the node-by-node
kernels its *segments* (one node range per row), in parallel
(``numba.prange``). Kernels allocate nothing, so the time loop is free of
temporaries. The arithmetic of one face
and of one node lives in small inlined functions, shared by both axes, so
that each numerical step has exactly one implementation.

How the kernels are put together for compile time (measured with
``benchmarks/compile.py``):

* numba's parallel passes take a time that grows much faster than the
  size of the loop they parallelise (the sweep, with every helper inlined
  into its parallel loop, took 90 - 200 s to compile, most of it in them).
  The large kernels therefore make their parallel loop call one function
  per band (:func:`_sweep_band`) or segment (:func:`_mark_range`,
  :func:`_gradients_of_range`).
  Those are compiled without numba's reference counting (``_nrt=False``:
  they allocate nothing), because reference counts of the arrays handed to
  inlined helpers would leave calls inside the inner loops, and LLVM does
  not vectorise a loop that calls a function. They are also compiled as
  numba compiles the body of a parallel loop, which it does not do for the
  functions that body calls (``_PART``): array arguments ``noalias`` and
  numpy's error model (see the rules for speed below).
* Helpers of scalars alone are compiled once and inlined by LLVM
  (``forceinline=True``) rather than inlined by numba at every call site,
  where each copy is typed and optimised again. Helpers that take arrays
  stay inlined by numba (``inline="always"``), for the same reason of
  reference counts.

One stage is :func:`sweep` over bands of rows: it reconstructs a row's nodes
once per axis, computes the fluxes and wave speeds of the row's faces into
per-band scratch rows and the row's rates of change from them, so the
fluxes never leave the cache; :func:`predict` then applies the step, which
the first stage of a step chooses from the wave speeds of the same sweep.
Outside the sweep a step is bound by memory traffic rather than arithmetic
(about 1.5 kB a node a step in double precision, against some 40 GB/s on
the machine of ``benchmarks/README.md``), so the node passes are few and
read and write only what they need.

How the kernels are written for speed (measured with ``benchmarks/throughput.py``); the
results are bitwise those of plain scalar loops:

* **Node indices are unsigned** (``np.uintp``). Numba wraps negative signed
  indices around (``a[-1]`` is the last item), which costs a compare and a
  select on every access and makes LLVM treat the neighbour loads of a row
  as gathers, so it declines to vectorise the loop. With unsigned indices
  the inner loops compile to SIMD code. Index arithmetic therefore uses only
  unsigned operands (``_ONE``, ``nc = np.uintp(n_cols)``): a signed one
  would promote the sum to float64, which numba refuses as an index, so a
  slip fails at compile time.
* **Inner loops have no branches around their body and no early returns**:
  every node or face is computed and the result selected (``x if c else
  y``), stores are unconditional. Loops that read neighbours run over
  interior nodes only: the perimeter is never evolved (``FiniteVolumeSolver``
  checks it), so the neighbours exist and no unsigned index can underflow.
* **No branch on a flag around stores**, even a loop-invariant one: it kept
  the loop from vectorising (hence the two loops of
  :func:`velocity_gradients` and of :func:`_store_row_fluxes`); nor a
  boolean returned in a tuple of floats by an inlined function, which did
  the same to the sweep.
* **Inner loops carry no floating-point reduction** (a sum or maximum cannot
  be vectorised without reassociating it): the wave speeds of a row are
  reduced in a separate short loop, the outflow summed per row over the few
  cells next to open nodes.
* No views (``a[band]``) and no tuples of arrays inside the kernels: the
  2-D scratch and prediction arrays are indexed in full. A function that
  numba inlines takes at most 30 arguments (CPython passes more as
  ``*args``, which numba cannot inline).
* **The solver's tables of per-node rows have staggered rows** (the state,
  the prediction and the terrain table, see
  :func:`~landlab_granularflow.solver.layout.node_table`): a kernel reads
  several rows at the same node, and rows whose length is a multiple of
  4 KiB would fall on the same cache sets and evict one another. Their rows
  are longer than the number of nodes; the kernels index nodes only, so a
  shape ``(rows, n_nodes)`` below means at least ``n_nodes`` columns.
* **Functions that hold inner loops and are not a parallel loop's body
  are compiled with ``noalias`` array arguments and numpy's error model**
  (``_PART``), as numba compiles a parallel loop's body. Without
  ``noalias`` LLVM must check at run time that no array a loop writes
  overlaps one it reads, and declines to vectorise a loop that needs more
  than a few checks ("too many memory checks needed": the face loops, which
  write six flux rows and read some twenty arrays, ran scalar and the sweep
  took 1.6 times as long). With Python's error model each division by a
  value that is not loop-invariant tests for zero and raises, an early exit
  from the loop that LLVM does not vectorise either (the rates of change,
  divided by ``1 + x d`` in :func:`_metric_fit`). The callers must not pass
  an array they write as another argument. LLVM says which loops it
  vectorises and why not: ``llvmlite.binding.set_option("",
  "-pass-remarks-missed=loop-vectorize")`` (and ``-pass-remarks-analysis``)
  before compiling the function alone, or count the ``vector.body`` blocks
  of its ``inspect_llvm``.
* **No calls of the exponential in a long loop body**: without a vector
  math library numba's ``math.exp`` is a call of the C library's ``exp``
  for each lane, some 7 ns a node, more than the rest of the rates of change
  (``math.sqrt`` becomes the square-root instruction). The metric factor's
  exponential has a loop of its own that calls it only where its argument is
  not zero (``exp(-0) = 1`` exactly), between two loops that vectorise. That
  loop is scalar even where it calls nothing (a branch per node), so rows
  where the argument is zero everywhere, as on a plane, fill the factors in
  a loop that vectorises instead.
* No ``fastmath``: NaN checks keep their meaning.
"""

import math

import numba as nb
import numpy as np
from numba.core import compiler

from .region import segment_bounds

#: Node kinds: evolved cells, open (outflow) boundary nodes, walls, and
#: looped (periodic) boundary nodes, which hold a copy of the state of the
#: cell on the opposite edge (see :func:`fill_looped`).
ACTIVE, OPEN, WALL, LOOPED = 0, 1, 2, 3

#: Rows of the terrain table (see :class:`landlab_granularflow.terrain.Terrain`).
(
    GRAVITY_X, GRAVITY_Y,
    INVERSE_METRIC_XX, INVERSE_METRIC_XY, INVERSE_METRIC_YY,
    METRIC_X, METRIC_Y,
    HESSIAN_XX, HESSIAN_XY, HESSIAN_YY,
    NORMAL_GRAVITY, COSINE, SLOPE_X, SLOPE_Y,
) = range(14)  # fmt: skip
N_TERRAIN_ROWS = 14

#: Rows of the prediction array that :func:`sweep` fills: thickness and
#: momentum after the stage without friction, and what the basal friction
#: law needs (3-D speed, normal load per unit thickness, bed-normal
#: thickness).
(
    PREDICTED_THICKNESS, PREDICTED_QX, PREDICTED_QY,
    PREDICTED_SPEED, PREDICTED_NORMAL_LOAD, PREDICTED_NORMAL_THICKNESS,
) = range(6)  # fmt: skip
N_PREDICTED_ROWS = 6

_JIT = {"cache": True, "nogil": True}
_PAR = {"cache": True, "nogil": True, "parallel": True}


class _NoAliasCompiler(compiler.Compiler):
    """Numba's compiler, with every array argument marked ``noalias`` for LLVM.

    Numba marks the arrays of a parallel loop's body so, but not those of a
    function it calls. Without the mark LLVM must check at run time that no
    array the loop writes overlaps one it reads, and it declines to
    vectorise a loop that needs more checks than a few (see the module
    docstring). Only for functions whose callers never pass an array they
    write as another argument: the mark promises LLVM that they do not.
    """

    def __init__(self, typingctx, targetctx, library, args, return_type, flags, locals):
        flags = flags.copy()
        flags.noalias = True
        super().__init__(typingctx, targetctx, library, args, return_type, flags, locals)


#: The functions that a parallel loop calls once per band or segment,
#: compiled as numba compiles the loop's body (see the module docstring).
_PART = {"_nrt": False, "error_model": "numpy", "pipeline_class": _NoAliasCompiler, **_JIT}

#: Unsigned zero and one, for index arithmetic (see the module docstring).
_ZERO = np.uintp(0)
_ONE = np.uintp(1)

#: Bits of the rest flags of a node (see :func:`mark_static`): friction holds
#: it at rest; the material on its face above (x-face, or y-face shifted by
#: ``Y_FLAGS``) is pushed up, or down, across it beyond static friction; the
#: node is at rest (held or not); its velocity is zero.
STATIC, PUSHES_UP, PUSHES_DOWN = 1, 2, 4
Y_FLAGS = 2
RESTING, STOPPED = 32, 64
#: A bit that :func:`_mark_range` sets and clears again: the node is to be
#: tested.
_TESTED = 128


@nb.njit(forceinline=True, **_JIT)
def _minmod(a, b):
    if a * b <= 0.0:
        return 0.0
    return a if abs(a) < abs(b) else b


@nb.njit(inline="always", **_JIT)
def _both_evolved(node, stride, kind):
    """True if both neighbours of ``node`` along ``stride`` are evolved."""
    return (kind[node - stride] == ACTIVE) & (kind[node + stride] == ACTIVE)


@nb.njit(inline="always", **_JIT)
def _limited_difference(values, node, stride, kind):
    """Minmod-limited difference of ``values`` across ``node`` along ``stride``.

    First order (zero) next to a node that is not evolved, so that walls and
    open boundaries never feed their ghost values into the reconstruction.
    ``node`` must be an interior node: the neighbours are read whatever
    their kind, and the limited difference is selected afterwards, which
    keeps the loops free of branches.
    """
    limited = _minmod(
        values[node] - values[node - stride], values[node + stride] - values[node]
    )
    return limited if _both_evolved(node, stride, kind) else 0.0


@nb.njit(inline="always", **_JIT)
def _limited_surface_difference(thickness, bed, node, stride, kind):
    """Minmod-limited difference of the free surface ``thickness + bed``."""
    here = thickness[node] + bed[node]
    limited = _minmod(
        here - thickness[node - stride] - bed[node - stride],
        thickness[node + stride] + bed[node + stride] - here,
    )
    return limited if _both_evolved(node, stride, kind) else 0.0


@nb.njit(inline="always", **_JIT)
def _surface_excess(thickness, bed, node, stride, kind):
    """Limited difference of the free surface less that of the bed across ``node``.

    Over wet neighbours only: a dry neighbour has no free surface, so the
    other side's differences stand for it (and on a plane the result is the
    limited thickness difference, at the back of a layer as at its front).
    """
    low = node - stride
    high = node + stride
    # Differences of thickness and bed summed, so that equal neighbours give
    # exactly zero.
    db_low = bed[node] - bed[low]
    db_high = bed[high] - bed[node]
    ds_low = (thickness[node] - thickness[low]) + db_low
    ds_high = (thickness[high] - thickness[node]) + db_high
    wet_low = thickness[low] > 0.0
    wet_high = thickness[high] > 0.0
    ds_low, db_low = (ds_low, db_low) if wet_low else (ds_high, db_high)
    ds_high, db_high = (ds_high, db_high) if wet_high else (ds_low, db_low)
    excess = _minmod(ds_low, ds_high) - _minmod(db_low, db_high)
    return excess if _both_evolved(node, stride, kind) & (wet_low | wet_high) else 0.0


@nb.njit(inline="always", **_JIT)
def _slopes(node, stride, thickness, normal, tangent, bed, kind, wb):
    """MUSCL slopes of ``node`` along ``stride``.

    Returns the limited differences of the thickness, the normal and the
    tangential velocity, and a fourth slope: with ``wb`` (hydrostatic
    reconstruction) the bed step, else :func:`_surface_excess`, which bounds
    the thickness on the faces (see :func:`_face_values`). The value on the face above the node is
    ``value + 0.5 * slope``, on the face below ``value - 0.5 * slope``.
    """
    d_h = _limited_difference(thickness, node, stride, kind)
    d_fourth = (
        _limited_surface_difference(thickness, bed, node, stride, kind) - d_h
        if wb
        else _surface_excess(thickness, bed, node, stride, kind)
    )
    return (
        d_h,
        _limited_difference(normal, node, stride, kind),
        _limited_difference(tangent, node, stride, kind),
        d_fourth,
    )


@nb.njit(forceinline=True, **_JIT)
def _face_pressure(g_f, h_l, h_r):
    """Pressure on a face, ``1/4 g_f (H_l^2 + H_r^2)``: the mean of the two sides'."""
    return 0.25 * g_f * (h_l * h_l + h_r * h_r)


@nb.njit(forceinline=True, **_JIT)
def _face_flux(
    k_low, k_high,
    h_l, u_l, t_l, b_l, kc_l, held_l, dry_l, pushes_l,
    h_r, u_r, t_r, b_r, kc_r, held_r, dry_r, pushes_r,
    g_f, nu_f, wb, conservative,
):  # fmt: skip
    """Rusanov flux across a face from the reconstructed states on its sides.

    ``k_low`` and ``k_high`` are the kinds of the nodes below and above the
    face, ``(h, u, t, b, kc)`` their face values of thickness, normal and
    tangential velocity, bed and earth-pressure coefficient (those of a node
    that is not evolved are ignored), ``g_f`` and ``nu_f`` the face gravity
    and wave-speed metric factor.

    Returns ``(mass, normal momentum, tangential momentum, pressure seen by
    the low node, pressure seen by the high node, wave speed)``. The pressure
    is ``1/2 g_f H^2`` (times the face K in the conservative form); with
    hydrostatic reconstruction each side sees its own unclipped pressure
    (Audusse et al. 2004). A wall is a mirror ghost, an open boundary a ghost
    that copies the inner state while the flow leaves and reflects otherwise.
    """
    # One function on purpose: split into helpers that return long tuples,
    # it kept LLVM from vectorising the sweep (measured). Callers that want
    # the speed alone take element 5 and LLVM drops the rest.
    #
    # Ghost states, selected rather than branched to (so that the face loops
    # vectorise): a wall or open side takes the other side's state; a looped
    # node holds a copy of a real cell and is used as it is.
    ghost_low = (k_low != ACTIVE) & (k_low != LOOPED)
    ghost_high = (k_high != ACTIVE) & (k_high != LOOPED)
    # An open boundary copies the inner state while the flow leaves through
    # it and reflects like a wall while the flow points inwards, so that it
    # never imports material.
    mirror_l = -u_r if (k_low == WALL) | (u_r > 0.0) else u_r
    mirror_r = -u_l if (k_high == WALL) | (u_l < 0.0) else u_l
    h_l, h_r = (h_r if ghost_low else h_l), (h_l if ghost_high else h_r)
    u_l, u_r = (mirror_l if ghost_low else u_l), (mirror_r if ghost_high else u_r)
    t_l, t_r = (t_r if ghost_low else t_l), (t_l if ghost_high else t_r)
    b_l, b_r = (b_r if ghost_low else b_l), (b_l if ghost_high else b_r)
    kc_l, kc_r = (kc_r if ghost_low else kc_l), (kc_l if ghost_high else kc_r)

    b_star = max(b_l, b_r)
    hs_l = max(0.0, h_l + b_l - b_star) if wb else h_l
    hs_r = max(0.0, h_r + b_r - b_star) if wb else h_r

    k_max = max(kc_l, kc_r)
    speed = max(abs(u_l), abs(u_r)) + math.sqrt(k_max * g_f * max(hs_l, hs_r) * nu_f)
    mass = 0.5 * (hs_l * u_l + hs_r * u_r) - 0.5 * speed * (hs_r - hs_l)
    mom_n = 0.5 * (hs_l * u_l * u_l + hs_r * u_r * u_r) - 0.5 * speed * (
        hs_r * u_r - hs_l * u_l
    )
    mom_t = 0.5 * (hs_l * u_l * t_l + hs_r * u_r * t_r) - 0.5 * speed * (
        hs_r * t_r - hs_l * t_l
    )
    p_centre = _face_pressure(g_f, hs_l, hs_r)
    p_low = p_centre + 0.5 * g_f * (h_l * h_l - hs_l * hs_l)
    p_high = p_centre + 0.5 * g_f * (h_r * h_r - hs_r * hs_r)
    # Faces next to held material: a cell that friction holds at rest (see
    # mark_static) or a residual layer (see _velocity). Held material sends
    # nothing across a face. Where the neighbour pushes into it harder than
    # friction holds (``pushes``, see _face_drive), the neighbour's material
    # enters with the plain flux, as it would spread onto dry ground, unless
    # that flux would take material out of the held side; otherwise a moving
    # neighbour's material enters upwind, as through an outflow boundary, and
    # none crosses while that flow points away, and each side feels its own
    # pressure: what friction holds pushes nothing, and a thin layer is not
    # blown away by a thick neighbour's. Two still sides (held or dry)
    # exchange nothing.
    still_l = held_l | dry_l
    still_r = held_r | dry_r
    into_l = held_l & (not still_r)
    into_r = held_r & (not still_l)
    sink_l = into_l & (not (pushes_r & (mass <= 0.0)))
    sink_r = into_r & (not (pushes_l & (mass >= 0.0)))
    sink = sink_l | sink_r
    closed = still_l & still_r
    entering = hs_r * min(u_r, 0.0) if sink_l else hs_l * max(u_l, 0.0)
    mass = entering if sink else (0.0 if closed else mass)
    mom_n = entering * (u_r if sink_l else u_l) if sink else (0.0 if closed else mom_n)
    mom_t = entering * (t_r if sink_l else t_l) if sink else (0.0 if closed else mom_t)
    # Written as the centred pressure of two equal sides, so that where the
    # sides are equal (a wall, or material at rest beside its like) the two
    # forms agree to the last bit.
    own = sink | closed
    own_l = _face_pressure(g_f, h_l, h_l)
    own_r = _face_pressure(g_f, h_r, h_r)
    p_low = own_l if own else p_low
    p_high = own_r if own else p_high
    # The conservative form puts the closure's K into the face pressure (the
    # mean of the two sides', each side's own where it feels its own
    # pressure); the seed form applies the cell's K to the net force instead
    # (see _rates_of_row).
    k_face = 0.5 * (kc_l + kc_r)
    p_low = p_low * (kc_l if own else k_face) if conservative else p_low
    p_high = p_high * (kc_r if own else k_face) if conservative else p_high
    # No flux where neither side is evolved.
    evolved = not (ghost_low & ghost_high)
    return (
        mass if evolved else 0.0,
        mom_n if evolved else 0.0,
        mom_t if evolved else 0.0,
        p_low if evolved else 0.0,
        p_high if evolved else 0.0,
        speed if evolved else 0.0,
    )


#: Rows per band of :func:`sweep`, the unit of its parallel loop. A band
#: reconstructs the row below its first one again, so bands are a few rows
#: high; their scratch rows stay in cache.
BAND_ROWS = 16

#: Slots of the slope scratch of a band (four slopes each, see
#: :func:`_slopes`): x-slopes of the current row, y-slopes of two rows.
_X_SLOPES, _Y_SLOPES, _OTHER_Y_SLOPES = 0, 4, 8
#: Rows of the slope scratch that hold the turn ``x`` of the metric term of
#: the current row's nodes and its factor ``exp(-x^2)`` (see
#: :func:`_metric_fit`).
_TURN, _BEND_FIT = 12, 13
#: Slots of the flux scratch of a band (the six values of :func:`_face_flux`
#: each): x-faces of the current row, y-faces below and above.
_X_FLUXES, _Y_FLUXES, _OTHER_Y_FLUXES = 0, 6, 12
#: Offset of the wave speed within a flux slot.
_SPEED = 5


def scratch_shapes(n_rows, n_cols):
    """Shapes of the slope and flux scratch arrays of :func:`sweep`."""
    n_bands = -(-n_rows // BAND_ROWS)
    return (n_bands, 14, n_cols), (n_bands, 18, n_cols)


def band_count(n_rows):
    """Number of bands of :data:`BAND_ROWS` rows (the last may be shorter)."""
    return -(-n_rows // BAND_ROWS)


@nb.njit(inline="always", **_JIT)
def _store_row_slopes(
    slopes, band, slot, row, n_rows, nc, stride, thickness, normal, tangent, bed, kind, wb,
    lo, hi,
):  # fmt: skip
    """Slopes along ``stride`` of the nodes ``lo <= col < hi`` of ``row`` into a slot.

    ``lo >= 1`` and ``hi <= n_cols - 1``: perimeter rows and columns are
    never evolved, so their slopes are never used and not computed (which
    keeps every neighbour index in range). The slopes of nodes that are not
    evolved are computed but never used.
    """
    if row < 1 or row > n_rows - 2:
        return
    start = np.uintp(row) * nc
    for col in range(lo, hi):
        d_h, d_n, d_t, d_b = _slopes(
            start + col, stride, thickness, normal, tangent, bed, kind, wb
        )
        slopes[band, slot, col] = d_h
        slopes[band, slot + 1, col] = d_n
        slopes[band, slot + 2, col] = d_t
        slopes[band, slot + 3, col] = d_b


@nb.njit(inline="always", **_JIT)
def _face_values(
    slopes, band, low_slot, high_slot, col, up, low, high, thickness, normal, tangent, bed,
    wb,
):  # fmt: skip
    """MUSCL values on the two sides of a face, from the stored slopes.

    The slopes of the low node are in ``low_slot`` at ``col``, those of the
    high node in ``high_slot`` at ``up``. Returns ``(h, u_n, u_t, b)`` on
    the low node's upper face, then on the high node's lower face.

    Without hydrostatic reconstruction the thickness on a face is also kept
    below what the reconstructed free surface leaves above the
    reconstructed bed: at the shore of a pile on a slope, where the surface
    lies below the bed of the face, the limited thickness difference alone
    would put material on the face that is not there, and the Rusanov
    diffusion would carry it up the slope. On a plane and wherever the
    surface follows the bed the bound is not reached.
    """
    s_low = slopes[band, low_slot + 3, col]
    s_high = slopes[band, high_slot + 3, up]
    h_low = thickness[low] + 0.5 * slopes[band, low_slot, col]
    h_high = thickness[high] - 0.5 * slopes[band, high_slot, up]
    h_low = h_low if wb else min(h_low, max(thickness[low] + 0.5 * s_low, 0.0))
    h_high = h_high if wb else min(h_high, max(thickness[high] - 0.5 * s_high, 0.0))
    return (
        h_low,
        normal[low] + 0.5 * slopes[band, low_slot + 1, col],
        tangent[low] + 0.5 * slopes[band, low_slot + 2, col],
        bed[low] + (0.5 * s_low if wb else 0.0),
        h_high,
        normal[high] - 0.5 * slopes[band, high_slot + 1, up],
        tangent[high] - 0.5 * slopes[band, high_slot + 2, up],
        bed[high] - (0.5 * s_high if wb else 0.0),
    )


@nb.njit(forceinline=True, **_JIT)
def _holds_state(kind):
    """True for an evolved cell or a looped node (a copy of one)."""
    return (kind == ACTIVE) | (kind == LOOPED)


@nb.njit(inline="always", **_JIT)
def _held(node, other, toward, thickness, static, film):
    """True where the material of ``node`` stays put on its face to ``other``.

    A static cell and a residual layer stay put (see :func:`mark_static`
    and :func:`_velocity`), and so does material that friction has stopped
    (velocity zero) where moving material of ``other`` flows into it
    (``toward``, its velocity pointing at ``node``): an
    arriving flow enters it as it would a held cell, rather than the
    centred flux carrying material at rest out against the flow, which on a
    flank would lift it up the slope to slide back for ever.
    """
    h = thickness[node]
    flags = static[node]
    # A dry node holds nothing, whatever its flag: only the active region's
    # flags are kept up to date, and outside it every node is dry.
    moves = (thickness[other] > film) & ((static[other] & STOPPED) == 0)
    struck = ((flags & STOPPED) != 0) & toward & moves
    return (h > 0.0) & (((flags & STATIC) != 0) | (h <= film) | struck)


@nb.njit(inline="always", **_JIT)
def _may_hold(node, thickness, static, film):
    """False where :func:`_held` is False for ``node`` on every face, whatever
    its neighbour: dry, and neither static, stopped nor a residual layer."""
    h = thickness[node]
    return (h > 0.0) & (((static[node] & (STATIC | STOPPED)) != 0) | (h <= film))


@nb.njit(inline="always", **_JIT)
def _row_may_hold(start, lo, hi, thickness, static, film):
    """True if a node ``lo <= col < hi`` of the row from node ``start`` may be held
    (see :func:`_may_hold`)."""
    holds = False
    for col in range(lo, hi):
        holds |= _may_hold(start + col, thickness, static, film)
    return holds


@nb.njit(inline="always", **_JIT)
def _store_face_flux(
    fluxes, band, slot, slopes, low_slot, high_slot, col, up, low, high, thickness, normal,
    tangent, bed, k_coef, kind, face_gravity, face_nu, held_l, held_r, pushes_up, pushes_down,
    wb, conservative,
):  # fmt: skip
    """Flux and wave speed of face ``col`` into a slot (see :func:`_store_row_fluxes`).

    ``held_l`` and ``held_r`` say whether the material of the low and the
    high node is held on the face, ``pushes_up`` and ``pushes_down`` are
    the face's push flags (see :func:`_face_flux`).
    """
    h_l, u_l, t_l, b_l, h_r, u_r, t_r, b_r = _face_values(
        slopes, band, low_slot, high_slot, col, up, low, high, thickness, normal, tangent, bed,
        wb,
    )  # fmt: skip
    # Held material only between cells and their looped copies: faces to
    # walls and open nodes carry the plain flux.
    evolved = _holds_state(kind[low]) & _holds_state(kind[high])
    m, fn, ft, pl, ph, speed = _face_flux(
        kind[low], kind[high],
        h_l, u_l, t_l, b_l, k_coef[low], evolved & held_l,
        evolved & (thickness[low] <= 0.0), pushes_up,
        h_r, u_r, t_r, b_r, k_coef[high], evolved & held_r,
        evolved & (thickness[high] <= 0.0), pushes_down,
        face_gravity[low], face_nu[low], wb, conservative,
    )  # fmt: skip
    fluxes[band, slot, col] = m
    fluxes[band, slot + 1, col] = fn
    fluxes[band, slot + 2, col] = ft
    fluxes[band, slot + 3, col] = pl
    fluxes[band, slot + 4, col] = ph
    fluxes[band, slot + _SPEED, col] = speed


@nb.njit(inline="always", **_JIT)
def _store_row_fluxes(
    fluxes, band, slot, slopes, low_slot, high_slot, shift, start, lo, hi, stride,
    thickness, normal, tangent, bed, k_coef, kind, face_gravity, face_nu, static, flag_shift,
    film, holds, wb, conservative,
):  # fmt: skip
    """Fluxes and wave speeds of the faces ``lo <= col < hi`` along ``stride`` into a slot.

    Face ``col`` lies between nodes ``start + col`` and ``start + col +
    stride``; the slopes of the low node are in ``low_slot`` at ``col``,
    those of the high node in ``high_slot`` at ``col + shift`` (the same row
    of slopes, one column on, for x-faces; the next row's for y-faces).
    ``holds`` is False if no node of the faces may be held (see
    :func:`_may_hold`).
    """
    # Two loops rather than the held tests at every face: where nothing may
    # be held (most rows of a flow) the faces skip them, which a flag passed
    # down to the face did not achieve.
    if holds:
        for col in range(lo, hi):
            low = start + col
            high = low + stride
            flags = static[low] >> flag_shift
            _store_face_flux(
                fluxes, band, slot, slopes, low_slot, high_slot, col, col + shift, low, high,
                thickness, normal, tangent, bed, k_coef, kind, face_gravity, face_nu,
                _held(low, high, normal[high] < 0.0, thickness, static, film),
                _held(high, low, normal[low] > 0.0, thickness, static, film),
                (flags & PUSHES_UP) != 0, (flags & PUSHES_DOWN) != 0, wb, conservative,
            )  # fmt: skip
    else:
        for col in range(lo, hi):
            low = start + col
            _store_face_flux(
                fluxes, band, slot, slopes, low_slot, high_slot, col, col + shift, low,
                low + stride, thickness, normal, tangent, bed, k_coef, kind, face_gravity,
                face_nu, False, False, False, False, wb, conservative,
            )  # fmt: skip


@nb.njit(inline="always", **_JIT)
def _row_max(fluxes, band, slot, lo, hi):
    """Largest of the wave speeds ``lo <= col < hi`` of a flux slot (0 if none)."""
    largest = 0.0
    for col in range(lo, hi):
        largest = max(largest, fluxes[band, slot + _SPEED, col])
    return largest


@nb.njit(forceinline=True, **_JIT)
def _crossing(u, v, dx, dy):
    """``|u_x| / dx + |u_y| / dy``, the rate at which the flow crosses a cell (1/s)."""
    return abs(u) / dx + abs(v) / dy


@nb.njit(inline="always", **_JIT)
def _curvature(i, u, v, terrain):
    """``kappa``, the normal curvature of the bed along the velocity ``(u, v)`` at ``i``."""
    return (
        u * u * terrain[HESSIAN_XX, i]
        + 2.0 * u * v * terrain[HESSIAN_XY, i]
        + v * v * terrain[HESSIAN_YY, i]
    )


@nb.njit(forceinline=True, **_JIT)
def _metric_turn(kappa, metric_x, metric_y, u, v, dx, dy):
    """The turn ``x = lambda l`` of the velocity across a cell (see :func:`_metric_fit`)."""
    along = -kappa * (metric_x * u + metric_y * v)
    rate = (u * u + v * v) * _crossing(u, v, dx, dy)
    return along / rate if rate > 0.0 else 0.0


@nb.njit(forceinline=True, **_JIT)
def _bend_fit(x):
    """``d = exp(-x^2)`` (see :func:`_metric_fit`); 1 without a call where ``x`` is zero."""
    return math.exp(-x * x) if x != 0.0 else 1.0


@nb.njit(forceinline=True, **_JIT)
def _metric_fit(x, bend_fit, u, v, dx, dy, h, inflow):
    """Factor of the metric term where the bed breaks within a cell.

    The metric term ``-kappa c^2 s`` turns the velocity of material that
    follows a bend of the bed: along a path it changes the horizontal speed
    at the relative rate ``lambda`` per metre (``lambda = a.u / |u|^3`` for
    its acceleration ``a``). Across one cell, of length ``l = |u| / (|u_x| /
    dx + |u_y| / dy)`` along the flow (the distance over which the upwind
    fluxes of both axes replace its content), it turns it by ``x = lambda
    l``. Where the bed is smooth ``x`` is small and the term stands. Where
    the slope changes within a cell by as much as the slope itself, as at
    the edge and the foot of the rock steps and cliffs of a DEM, the flow
    does not follow the bed: it leaves a convex edge keeping its horizontal
    speed, and at a concave foot it strikes the bench below and loses its
    speed normal to it; it keeps, in both cases, about the horizontal speed
    it had, as without the term. As a cell-centred source the term would
    also turn the flow there without bound: in steady flow through the cell
    it multiplies the speed by ``1 / (1 - x)``, which has no limit as ``x``
    nears 1 (a thin layer at the foot of a 15 m step reached 1,000 m/s).
    The factor ``d = exp(-x^2)`` keeps the term where the bed bends little
    within a cell (it changes it by ``x^2``, at second order in the
    spacing) and removes it where the bed breaks; ``|x| d`` never exceeds
    0.43.

    The explicit source is not symmetric: a convex cell multiplies the
    speed of steady flow by ``1 / (1 + |x| d)``, a concave one by ``1 / (1
    - x d)``, so that the edge and the foot of a step, whose bends are
    equal and opposite, would together speed the flow up by ``1 / (1 -
    (x d)^2)`` and a flight of steps would make energy at each. Where the
    term speeds the flow up it is therefore scaled by ``1 / (1 + x d)``
    too, which makes that cell's factor ``1 + x d``, the inverse of the
    convex one (a first-order change where the bed is smooth).

    A concave cell, moreover, turns only the material that arrives: a cell
    that drains has turned its content already, and a source that kept
    turning it would drive its speed as ``du/dt ~ u^2`` to infinity in
    finite time. The factor is therefore also at most the cell's
    ``inflow`` (m/s: the volume that enters per unit area and time) over
    the rate ``h (|u_x| / dx + |u_y| / dy)`` at which the outflow replaces
    its content, which is 1 in steady flow.

    ``x`` is the turn (:func:`_metric_turn`), ``bend_fit`` its ``d``
    (:func:`_bend_fit`): the sweep computes them in loops of their own, so
    that the loop of the rates of change vectorises (the exponential is a
    call) and the exponential is called only where the flow turns at all.
    """
    crossing = _crossing(u, v, dx, dy)
    fit = bend_fit
    arriving = min(inflow / (h * crossing), 1.0) if h * crossing > 0.0 else 1.0
    return fit * arriving / (1.0 + x * fit) if x > 0.0 else fit


@nb.njit(inline="always", **_JIT)
def _rates_of_row(
    band, row, nc, dx, dy, thickness, u, v, kx, ky, kind, terrain, slopes, y_slot, fluxes,
    south_slot, north_slot, film, centripetal, seed_form, wb, predicted, lo, hi,
):  # fmt: skip
    """Rates of change of the nodes ``lo <= col < hi`` of ``row`` without basal friction.

    The form B update: ``terrain`` has shape ``(N_TERRAIN_ROWS, n_nodes)``,
    rows as named by the module constants (see
    :class:`landlab_granularflow.terrain.Terrain`); the fluxes of the row's
    x-faces and of the y-faces below and above it are in the band's flux
    slots, the slopes of its nodes in the slope slots (for the bed step of
    the hydrostatic reconstruction); the rows :data:`_TURN` and
    :data:`_BEND_FIT` of the slope scratch are its own.

    Writes the rates ``dH/dt``, ``dq_x/dt`` and ``dq_y/dt`` into the
    thickness and momentum rows of ``predicted`` (see
    :data:`PREDICTED_THICKNESS`), where :func:`predict` turns them into the
    state after a step, and the basal normal load per unit thickness ``c (g
    + f_c kappa)_+``; zeros at nodes that are not evolved. Every node is
    computed, so that the loop vectorises (skipping the nodes that are not
    evolved would be a branch around the body). None of it depends on the
    step, which is chosen from the wave speeds of the same sweep.
    """
    start = np.uintp(row) * nc
    # The turns of the metric term and their factors exp(-x^2) first, in
    # loops of their own (see _metric_fit).
    turns = False
    for col in range(lo, hi):
        i = start + col
        x = _metric_turn(
            _curvature(i, u[i], v[i], terrain), terrain[METRIC_X, i], terrain[METRIC_Y, i],
            u[i], v[i], dx, dy,
        )  # fmt: skip
        slopes[band, _TURN, col] = x
        turns |= x != 0.0
    # The loop that calls the exponential is scalar even where it calls
    # nothing: rows where the flow turns nowhere (on a plane, every row)
    # take the factors exp(-0) = 1 in a loop that vectorises.
    if turns:
        for col in range(lo, hi):
            slopes[band, _BEND_FIT, col] = _bend_fit(slopes[band, _TURN, col])
    else:
        for col in range(lo, hi):
            slopes[band, _BEND_FIT, col] = 1.0
    for col in range(lo, hi):
        i = start + col
        west = col - _ONE
        d_h = -(fluxes[band, _X_FLUXES, col] - fluxes[band, _X_FLUXES, west]) / dx - (
            fluxes[band, north_slot, col] - fluxes[band, south_slot, col]
        ) / dy
        adv_x = -(fluxes[band, _X_FLUXES + 1, col] - fluxes[band, _X_FLUXES + 1, west]) / dx - (
            fluxes[band, north_slot + 2, col] - fluxes[band, south_slot + 2, col]
        ) / dy
        adv_y = -(fluxes[band, _X_FLUXES + 2, col] - fluxes[band, _X_FLUXES + 2, west]) / dx - (
            fluxes[band, north_slot + 1, col] - fluxes[band, south_slot + 1, col]
        ) / dy

        h = thickness[i]
        force_x = -(fluxes[band, _X_FLUXES + 3, col] - fluxes[band, _X_FLUXES + 4, west]) / dx
        force_y = -(fluxes[band, north_slot + 3, col] - fluxes[band, south_slot + 4, col]) / dy
        if seed_form:
            force_x *= kx[i]
            force_y *= ky[i]
        if wb:
            # Centred in-cell bed term of the second-order hydrostatic
            # reconstruction: -g_n H db, with db the reconstructed bed step.
            bed_x = slopes[band, _X_SLOPES + 3, col]
            bed_y = slopes[band, y_slot + 3, col]
            force_x -= terrain[NORMAL_GRAVITY, i] * h * bed_x / dx
            force_y -= terrain[NORMAL_GRAVITY, i] * h * bed_y / dy
        force_x += h * terrain[GRAVITY_X, i]
        force_y += h * terrain[GRAVITY_Y, i]

        ui = u[i]
        vi = v[i]
        kappa = _curvature(i, ui, vi, terrain)
        acc_x = (
            terrain[INVERSE_METRIC_XX, i] * force_x
            + terrain[INVERSE_METRIC_XY, i] * force_y
        )
        acc_y = (
            terrain[INVERSE_METRIC_XY, i] * force_x
            + terrain[INVERSE_METRIC_YY, i] * force_y
        )
        # The metric term keeps wet material on the bed, fitted to the cell
        # (see _metric_fit).
        wet = h > film
        inflow = (
            max(fluxes[band, _X_FLUXES, west], 0.0) - min(fluxes[band, _X_FLUXES, col], 0.0)
        ) / dx + (
            max(fluxes[band, south_slot, col], 0.0) - min(fluxes[band, north_slot, col], 0.0)
        ) / dy
        fit = _metric_fit(
            slopes[band, _TURN, col], slopes[band, _BEND_FIT, col], ui, vi, dx, dy, h, inflow
        )
        acc_x = acc_x - fit * kappa * h * terrain[METRIC_X, i] if wet else acc_x
        acc_y = acc_y - fit * kappa * h * terrain[METRIC_Y, i] if wet else acc_y

        load = max(
            terrain[NORMAL_GRAVITY, i] + centripetal * terrain[COSINE, i] * kappa,
            0.0,
        )
        # Stored unconditionally (a conditional store is a branch), zero
        # where the node is not evolved.
        active = kind[i] == ACTIVE
        predicted[PREDICTED_THICKNESS, i] = d_h if active else 0.0
        predicted[PREDICTED_QX, i] = adv_x + acc_x if active else 0.0
        predicted[PREDICTED_QY, i] = adv_y + acc_y if active else 0.0
        predicted[PREDICTED_NORMAL_LOAD, i] = load if active else 0.0


@nb.njit(**_PAR)
def predict(segments, dt, thickness, qx, qy, kind, terrain, predicted):
    """The state of the segments' nodes after ``dt``, from the rates :func:`sweep` left.

    Turns the rates in the thickness and momentum rows of ``predicted`` into
    the predicted thickness (clipped at zero) and momentum, and fills the
    predicted 3-D speed ``|U| = sqrt(u.G u)`` and bed-normal thickness ``c
    H`` (zeros at nodes that are not evolved).

    Returns the number of wet evolved cells whose thickness the step would
    have driven below zero: the step was too long for positivity, and the
    solver takes it again, shorter.
    """
    overshot = 0
    for s in nb.prange(segments.shape[0]):
        first, stop = segment_bounds(segments, s)
        for i in range(first, stop):
            h = thickness[i]
            active = kind[i] == ACTIVE
            h_raw = h + dt * predicted[PREDICTED_THICKNESS, i]
            overshot += (h_raw < 0.0) & (h > 0.0) & active
            h_new = max(h_raw, 0.0)
            px = qx[i] + dt * predicted[PREDICTED_QX, i]
            py = qy[i] + dt * predicted[PREDICTED_QY, i]
            un = px / h_new
            vn = py / h_new
            w = un * terrain[SLOPE_X, i] + vn * terrain[SLOPE_Y, i]
            speed = math.sqrt(un * un + vn * vn + w * w) if h_new > 0.0 else 0.0
            predicted[PREDICTED_THICKNESS, i] = h_new if active else 0.0
            predicted[PREDICTED_QX, i] = px if active else 0.0
            predicted[PREDICTED_QY, i] = py if active else 0.0
            predicted[PREDICTED_SPEED, i] = speed if active else 0.0
            predicted[PREDICTED_NORMAL_THICKNESS, i] = (
                terrain[COSINE, i] * h_new if active else 0.0
            )
    return overshot


@nb.njit(inline="always", **_JIT)
def _row_outflow(
    band, row, nc, dx, dy, kind, fluxes, south_slot, north_slot, boundary_nodes, boundary_start,
    lo, hi,
):  # fmt: skip
    """Volume flux (m^3/s) out of the cells ``lo <= col < hi`` of ``row`` to open nodes.

    ``boundary_nodes[boundary_start[row]:boundary_start[row + 1]]`` are the
    evolved cells of the row next to an open node. Held material (see
    :func:`_face_flux`) matters only between evolved cells, so the raw mass
    fluxes of faces to open nodes are the ones the cells lose. Cells outside
    the span are dry and lose nothing.
    """
    start = np.uintp(row) * nc
    outflow = 0.0
    for k in range(boundary_start[row], boundary_start[row + 1]):
        i = np.uintp(boundary_nodes[k])
        col = i - start
        if col < lo or col >= hi:
            continue
        leaving = 0.0
        if kind[i + _ONE] == OPEN:
            leaving += fluxes[band, _X_FLUXES, col] * dy
        if kind[i - _ONE] == OPEN:
            leaving -= fluxes[band, _X_FLUXES, col - _ONE] * dy
        if kind[i + nc] == OPEN:
            leaving += fluxes[band, north_slot, col] * dx
        if kind[i - nc] == OPEN:
            leaving -= fluxes[band, south_slot, col] * dx
        outflow += leaving
    return outflow


@nb.njit(**_PAR)
def sweep(
    n_cols, dx, dy, thickness, u, v, kx, ky, kind, terrain, bed, face_gravity_x,
    face_gravity_y, face_nu_x, face_nu_y, static, film, centripetal, seed_form, wb,
    conservative, boundary_nodes, boundary_start, bands, spans, slopes, fluxes, band_speed,
    band_outflow, predicted,
):  # fmt: skip
    """Face fluxes, wave speeds and the nodes' rates of change of a stage.

    The rows are split into bands of :data:`BAND_ROWS` rows; the sweep
    visits the bands listed in ``bands``, each over its span of columns
    ``spans[band, 0] <= col < spans[band, 1]`` (a tile of the active
    region, see :mod:`.region`; the span lies within the interior
    columns).

    :func:`_rates_of_row` writes the rates of change of the tile's nodes
    into ``predicted`` (shape ``(N_PREDICTED_ROWS, n_nodes)``), where
    :func:`predict` turns them into the state after a step;
    ``band_speed[band, 0]`` and ``band_speed[band, 1]`` receive the largest
    x and y wave speeds of the faces of the band's nodes (for the CFL
    condition, so that a stage needs one sweep whether it chooses the step
    or not) and ``band_outflow[band]`` the volume flux (m^3/s) out of the
    tile through open boundaries. Entries of other bands are not written.

    A band is swept upwards; each row reconstructs its nodes once per axis
    (``slopes``), computes the fluxes of its x-faces and of the y-faces
    above it (``fluxes``), and updates its nodes from those and the y-fluxes
    below it, kept from the row before. The fluxes never leave the cache.
    ``slopes`` and ``fluxes`` are scratch of the shapes
    :func:`scratch_shapes` gives. ``static`` holds the rest flags that
    :func:`mark_static` made from the same state (see :func:`_face_flux`).
    """
    for k in nb.prange(bands.size):
        band = bands[k]
        fastest_x, fastest_y, outflow = _sweep_band(
            band, n_cols, dx, dy, thickness, u, v, kx, ky, kind, terrain, bed, face_gravity_x,
            face_gravity_y, face_nu_x, face_nu_y, static, film, centripetal, seed_form, wb,
            conservative, boundary_nodes, boundary_start, spans, slopes, fluxes, predicted,
        )  # fmt: skip
        band_speed[band, 0] = fastest_x
        band_speed[band, 1] = fastest_y
        band_outflow[band] = outflow


@nb.njit(**_PART)
def _sweep_band(
    band, n_cols, dx, dy, thickness, u, v, kx, ky, kind, terrain, bed, face_gravity_x,
    face_gravity_y, face_nu_x, face_nu_y, static, film, centripetal, seed_form, wb,
    conservative, boundary_nodes, boundary_start, spans, slopes, fluxes, predicted,
):  # fmt: skip
    """The sweep of one band (see :func:`sweep`): returns its largest x and y
    wave speeds and its outflow.

    A function of its own, called once per band from the parallel loop, for
    compile time (see the module docstring).
    """
    n_rows = thickness.size // n_cols
    nc = np.uintp(n_cols)
    lo = np.uintp(spans[band, 0])
    hi = np.uintp(spans[band, 1])
    # The x-faces of the span's nodes, and the nodes on both sides of
    # them (without the perimeter columns, whose slopes are never used).
    face_lo = lo - _ONE
    slope_lo = max(face_lo, _ONE)
    slope_hi = min(hi + _ONE, nc - _ONE)
    first = band * BAND_ROWS
    last = min(first + BAND_ROWS, n_rows)
    fastest_x = 0.0
    fastest_y = 0.0
    outflow = 0.0
    y_here = _Y_SLOPES
    y_next = _OTHER_Y_SLOPES
    south = _Y_FLUXES
    north = _OTHER_Y_FLUXES
    _store_row_slopes(
        slopes, band, y_here, first, n_rows, nc, nc, thickness, v, u, bed, kind, wb, lo, hi
    )  # fmt: skip
    # Whether a node of the faces of a row may be held (see _store_row_fluxes):
    # the x-faces of the span's nodes join the columns face_lo to hi.
    holds_here = _row_may_hold(np.uintp(first) * nc, face_lo, hi + _ONE, thickness, static, film)
    if first > 0:
        # The y-faces below the band, for the update of its first row
        # (their speeds are the previous band's).
        _store_row_slopes(
            slopes, band, y_next, first - 1, n_rows, nc, nc, thickness, v, u, bed, kind,
            wb, lo, hi,
        )  # fmt: skip
        below = np.uintp(first - 1) * nc
        _store_row_fluxes(
            fluxes, band, south, slopes, y_next, y_here, _ZERO, below, lo, hi, nc, thickness,
            v, u, bed, ky, kind, face_gravity_y, face_nu_y, static, Y_FLAGS, film,
            holds_here | _row_may_hold(below, lo, hi, thickness, static, film), wb,
            conservative,
        )  # fmt: skip
    # The last row of the raster is perimeter: nothing above it, and
    # its x-faces join nodes that are not evolved.
    for row in range(first, min(last, n_rows - 1)):
        start = np.uintp(row) * nc
        _store_row_slopes(
            slopes, band, _X_SLOPES, row, n_rows, nc, _ONE, thickness, u, v, bed, kind, wb,
            slope_lo, slope_hi,
        )  # fmt: skip
        _store_row_slopes(
            slopes, band, y_next, row + 1, n_rows, nc, nc, thickness, v, u, bed, kind, wb,
            lo, hi,
        )  # fmt: skip
        holds_next = _row_may_hold(start + nc, face_lo, hi + _ONE, thickness, static, film)
        # The y-faces above this row (below the next one), and for
        # interior rows the x-faces and the rates of change.
        _store_row_fluxes(
            fluxes, band, north, slopes, y_here, y_next, _ZERO, start, lo, hi, nc,
            thickness, v, u, bed, ky, kind, face_gravity_y, face_nu_y, static, Y_FLAGS,
            film, holds_here | holds_next, wb, conservative,
        )  # fmt: skip
        fastest_y = max(fastest_y, _row_max(fluxes, band, north, lo, hi))
        if row > 0:
            _store_row_fluxes(
                fluxes, band, _X_FLUXES, slopes, _X_SLOPES, _X_SLOPES, _ONE, start,
                face_lo, hi, _ONE, thickness, u, v, bed, kx, kind, face_gravity_x,
                face_nu_x, static, 0, film, holds_here, wb, conservative,
            )  # fmt: skip
            fastest_x = max(fastest_x, _row_max(fluxes, band, _X_FLUXES, face_lo, hi))
            _rates_of_row(
                band, row, nc, dx, dy, thickness, u, v, kx, ky, kind, terrain, slopes,
                y_here, fluxes, south, north, film, centripetal, seed_form, wb,
                predicted, lo, hi,
            )  # fmt: skip
            outflow += _row_outflow(
                band, row, nc, dx, dy, kind, fluxes, south, north, boundary_nodes,
                boundary_start, lo, hi,
            )  # fmt: skip
        y_here, y_next = y_next, y_here
        south, north = north, south
        holds_here = holds_next
    return fastest_x, fastest_y, outflow


@nb.njit(forceinline=True, **_JIT)
def _velocity(h, qx, qy, film):
    """Velocities ``u = q / H`` of material thicker than the film, else zero.

    Returns ``(u, v, qx, qy)``: a residual layer (``H <= film``, see
    :func:`_held`) holds still, so its momentum is reset to zero.
    """
    moving = h > film
    # Divided by 1 where dry, so that the division is safe to compute for
    # every node and the select needs no branch.
    safe = h if moving else 1.0
    u = qx / safe if moving else 0.0
    v = qy / safe if moving else 0.0
    return u, v, (qx if moving else 0.0), (qy if moving else 0.0)


@nb.njit(**_PAR)
def velocities(segments, thickness, qx, qy, film, u, v):
    """Velocities of the segments' nodes (see :func:`_velocity`).

    ``segments`` holds ``(start, stop)`` node ranges (see :mod:`.region`).
    The momentum of residual layers is reset to zero in place.
    """
    for s in nb.prange(segments.shape[0]):
        first, stop = segment_bounds(segments, s)
        for i in range(first, stop):
            ui, vi, pxi, pyi = _velocity(thickness[i], qx[i], qy[i], film)
            u[i] = ui
            v[i] = vi
            qx[i] = pxi
            qy[i] = pyi


@nb.njit(inline="always", **_JIT)
def _derivative(values, i, stride, spacing, usable_low, usable_high):
    """Central difference, one-sided where only one neighbour is usable, else 0.

    All three differences are computed and one is selected, so that the
    loop has no branches to vectorise around (the neighbours exist: ``i``
    is an interior node).
    """
    low = values[i - stride]
    here = values[i]
    high = values[i + stride]
    central = (high - low) / (2.0 * spacing)
    forward = (high - here) / spacing
    backward = (here - low) / spacing
    one_sided = forward if usable_high else (backward if usable_low else 0.0)
    return central if usable_low and usable_high else one_sided


@nb.njit(inline="always", **_JIT)
def _wet(i, thickness, kind, film):
    """True at a wet evolved cell."""
    return (kind[i] == ACTIVE) & (thickness[i] > film)


@nb.njit(inline="always", **_JIT)
def _gradients_at(i, nc, dx, dy, thickness, u, v, kind, film):
    """``du/dx, du/dy, dv/dx, dv/dy`` at node ``i`` (see :func:`velocity_gradients`)."""
    dry = (kind[i] != ACTIVE) | (thickness[i] <= film)
    west = _wet(i - _ONE, thickness, kind, film)
    east = _wet(i + _ONE, thickness, kind, film)
    south = _wet(i - nc, thickness, kind, film)
    north = _wet(i + nc, thickness, kind, film)
    du_dx = _derivative(u, i, _ONE, dx, west, east)
    du_dy = _derivative(u, i, nc, dy, south, north)
    dv_dx = _derivative(v, i, _ONE, dx, west, east)
    dv_dy = _derivative(v, i, nc, dy, south, north)
    return (
        0.0 if dry else du_dx,
        0.0 if dry else du_dy,
        0.0 if dry else dv_dx,
        0.0 if dry else dv_dy,
    )


@nb.njit(**_PAR)
def velocity_gradients(
    segments, n_cols, dx, dy, thickness, u, v, kind, film, shear, gradients
):  # fmt: skip
    """Velocity gradients at the segments' wet evolved nodes, ``gradients[0:4]
    = du/dx, du/dy, dv/dx, dv/dy``; central, one-sided next to dry or
    non-evolved nodes, zero at dry nodes.

    Without ``shear`` only the normal rates ``du/dx`` and ``dv/dy`` are
    written (rows 0 and 3), for closures that read no more: the pass is
    bound by memory traffic, and two rows fewer are a third of it.

    The segments hold interior nodes only (the perimeter is never evolved),
    so every neighbour exists.
    """
    nc = np.uintp(n_cols)
    for s in nb.prange(segments.shape[0]):
        first, stop = segment_bounds(segments, s)
        _gradients_of_range(first, stop, nc, dx, dy, thickness, u, v, kind, film, shear, gradients)


@nb.njit(**_PART)
def _gradients_of_range(first, stop, nc, dx, dy, thickness, u, v, kind, film, shear, gradients):
    """The velocity gradients of the nodes ``first <= i < stop`` (see
    :func:`velocity_gradients`).

    A function of its own, called once per segment from the parallel loop,
    for compile time (see the module docstring).
    """
    # Two loops rather than a branch on ``shear`` around the stores, which
    # would keep the loop from vectorising.
    if shear:
        for i in range(first, stop):
            du_dx, du_dy, dv_dx, dv_dy = _gradients_at(
                i, nc, dx, dy, thickness, u, v, kind, film
            )
            gradients[0, i] = du_dx
            gradients[1, i] = du_dy
            gradients[2, i] = dv_dx
            gradients[3, i] = dv_dy
    else:
        for i in range(first, stop):
            du_dx, _, _, dv_dy = _gradients_at(i, nc, dx, dy, thickness, u, v, kind, film)
            gradients[0, i] = du_dx
            gradients[3, i] = dv_dy


@nb.njit(inline="always", **_JIT)
def _face_drive(i, j, ahead, spacing, thickness, terrain, gravity_row, bed, face_gravity,
                face_nu, wb):  # fmt: skip
    """What drives the material between nodes ``i`` and ``j`` from ``i`` to ``j``.

    Per unit width, projected with the face's inverse metric: the pressures
    of the two sides on the face per unit earth-pressure coefficient, ``1/2
    g_f H^2``, and gravity along the bed on the material of mean thickness
    between the two cell centres. ``ahead`` is True if ``j`` lies on the
    positive side of ``i``. Returns ``(pressure of i, pressure of j,
    gravity, mass)``; the force is ``K_i p_i - K_j p_j + gravity``, and the
    mass per unit width (per unit bulk density) turns it into an
    acceleration.
    """
    face = i if ahead else j
    h_i = thickness[i]
    h_j = thickness[j]
    mean_h = 0.5 * (h_i + h_j)
    toward = 1.0 if ahead else -1.0
    drive = toward * 0.5 * (terrain[gravity_row, i] + terrain[gravity_row, j]) * spacing
    # With hydrostatic reconstruction the bed slope is not in the driving
    # gravity of the terrain (see reference_plane_terrain).
    normal_gravity = 0.5 * (terrain[NORMAL_GRAVITY, i] + terrain[NORMAL_GRAVITY, j])
    drive = drive - normal_gravity * (bed[j] - bed[i]) if wb else drive
    projection = math.sqrt(face_nu[face])
    scale = 0.5 * face_gravity[face] * projection
    return (
        scale * (h_i * h_i),
        scale * (h_j * h_j),
        mean_h * drive * projection,
        mean_h * spacing,
    )


@nb.njit(inline="always", **_JIT)
def _face_friction(i, j, terrain, static_friction):
    """Static friction per unit mass between nodes ``i`` and ``j``, ``mu_0 N`` (m/s^2)."""
    return (
        0.25 * (static_friction[i] + static_friction[j])
        * (terrain[NORMAL_GRAVITY, i] + terrain[NORMAL_GRAVITY, j])
    )  # fmt: skip


@nb.njit(forceinline=True, **_JIT)
def _least_push(slope, offset, k_low, k_high):
    """The smallest ``K slope + offset`` over ``k_low <= K <= k_high``."""
    return offset + slope * (k_low if slope > 0.0 else k_high)


@nb.njit(forceinline=True, **_JIT)
def _nearest_to_zero(slope, offset, k_low, k_high):
    """The value of ``K slope + offset`` nearest zero over ``k_low <= K <= k_high``."""
    low = offset + slope * k_low
    high = offset + slope * k_high
    crosses = (low <= 0.0) != (high <= 0.0)
    return 0.0 if crosses else (low if abs(low) < abs(high) else high)


@nb.njit(inline="always", **_JIT)
def _slow(i, u, v, terrain, static_friction, dt):
    """True if node ``i`` moves slower than static friction's speed loss in a step ``dt``.

    ``|U| <= dt mu_0 N``, with ``|U|`` the 3-D speed: friction stops such
    material within the step unless something drives it.
    """
    w = u[i] * terrain[SLOPE_X, i] + v[i] * terrain[SLOPE_Y, i]
    stoppable = dt * static_friction[i] * terrain[NORMAL_GRAVITY, i]
    return u[i] * u[i] + v[i] * v[i] + w * w <= stoppable * stoppable


@nb.njit(inline="always", **_JIT)
def _push_flags(i, j, p_i, p_j, gravity, holding, k_coef):
    """:data:`PUSHES_UP` if the material on the face from ``i`` up to ``j`` is
    driven up across it harder than static friction ``holding`` holds it
    (with the closure's coefficients on both sides), :data:`PUSHES_DOWN` if
    down (see :func:`_face_drive`)."""
    push = k_coef[i] * p_i - k_coef[j] * p_j + gravity
    return (PUSHES_UP if push > holding else 0) | (PUSHES_DOWN if -push > holding else 0)


@nb.njit(inline="always", **_JIT)
def _face_flags(i, stride, spacing, thickness, k_coef, terrain, gravity_row, bed, face_gravity,
                face_nu, static_friction, wb):  # fmt: skip
    """The :func:`_push_flags` of the face above node ``i`` along ``stride``."""
    high = i + stride
    p_i, p_high, gravity, mass = _face_drive(
        i, high, True, spacing, thickness, terrain, gravity_row, bed, face_gravity, face_nu, wb
    )  # fmt: skip
    holding = _face_friction(i, high, terrain, static_friction) * mass
    return _push_flags(i, high, p_i, p_high, gravity, holding, k_coef)


@nb.njit(forceinline=True, **_JIT)
def _eligible(slow, flags):
    """True if material at rest may be held: it was static in the ``flags`` of
    the previous pass, or it has come to rest since (``slow`` now, not at
    rest then). A cell at rest that the previous flags did not hold stays
    unheld until it moves again (see :func:`mark_static`)."""
    return ((flags & STATIC) != 0) | (slow & ((flags & RESTING) == 0))


@nb.njit(inline="always", **_JIT)
def _supports(j, ahead, thickness, u, v, normal, terrain, static_friction, film, dt, previous):
    """True if node ``j`` can bear a lateral stress of material at rest beside it.

    Dry ground, walls and residual layers can, and so can material that
    flows into the cell beside (it enters a held cell, see
    :func:`_face_flux`; ``ahead`` if ``j`` lies on the positive side) and
    material at rest that may be held itself (see :func:`_eligible`).
    Material at rest that is about to move away cannot: a cell is not
    propped up by a neighbour that is not held.
    """
    into = (normal[j] < 0.0) if ahead else (normal[j] > 0.0)
    held = _eligible(_slow(j, u, v, terrain, static_friction, dt), previous[j])
    return (thickness[j] <= film) | into | held


@nb.njit(inline="always", **_JIT)
def _axis_drive(
    i, stride, spacing, thickness, u, v, normal, k_coef, kind, terrain, gravity_row, bed,
    face_gravity, face_nu, static_friction, k_rest, film, dt, previous, wb,
):  # fmt: skip
    """Along one axis: whether material at rest at ``i`` yields across a face, the
    least driving acceleration of the cell along the axis (m/s^2), and the
    :data:`PUSHES_UP` and :data:`PUSHES_DOWN` flags of its face above.

    ``normal`` is the velocity along the axis. Beside a neighbour that
    supports it (see :func:`_supports`), material at rest may take any
    earth-pressure coefficient between the closure's limits at rest,
    ``k_low`` and ``k_high`` from ``k_rest`` (see :func:`mark_static`; with
    no columns, ``k_coef[i]``), a statically admissible lateral stress (the
    active and passive limits of a Mohr-Coulomb material), the same on both
    sides of the face; beside one that does not, any coefficient from the
    lower limit up to the closure's face coefficient: material can always
    relax its lateral stress towards the active limit, but a neighbour that
    is not held cannot prop it up with more than the closure gives.

    A face to an evolved neighbour *yields* if, for every admissible
    coefficient, the force that drives the material between the two nodes
    out of ``i`` (see :func:`_face_drive`) exceeds the static friction the
    bed can exert on it, ``mu_0 N`` times its mass (the two nodes' means).
    The cell's acceleration along the axis is the mean of its two faces'
    (the one face's next to a node that is not evolved, none towards a
    wall), with the admissible coefficient that makes it least.

    The cell's own pressure on both faces is the mean of the two faces'
    (their face gravity and metric differ): a cell weighed with one face's
    pressure is weighed differently from its mirror image, whose faces are
    swapped, and a flow symmetric about an axis would take asymmetric rest
    decisions.

    The flags say whether the material on the face above is driven up
    across it, or down, harder than static friction holds it, with the
    closure's coefficients on both sides: where one side is held, whether
    the other pushes into it (see :func:`_face_flux`).
    """
    columns = k_rest.shape[1]
    j = _ZERO if columns == 1 else i
    k_low = k_rest[0, j] if columns else k_coef[i]
    k_high = k_rest[1, j] if columns else k_coef[i]
    low = i - stride
    high = i + stride
    p_i, p_high, g_high, mass_high = _face_drive(
        i, high, True, spacing, thickness, terrain, gravity_row, bed, face_gravity, face_nu, wb
    )  # fmt: skip
    p_i_low, p_low, g_low, mass_low = _face_drive(
        i, low, False, spacing, thickness, terrain, gravity_row, bed, face_gravity, face_nu, wb
    )  # fmt: skip
    p_cell = 0.5 * (p_i + p_i_low)
    c_high = p_cell - p_high
    c_low = p_cell - p_low
    evolved_high = _holds_state(kind[high])
    evolved_low = _holds_state(kind[low])
    held_high = _supports(
        high, True, thickness, u, v, normal, terrain, static_friction, film, dt, previous
    )  # fmt: skip
    held_low = _supports(
        low, False, thickness, u, v, normal, terrain, static_friction, film, dt, previous
    )  # fmt: skip
    k_face_high = 0.5 * (k_coef[i] + k_coef[high])
    k_face_low = 0.5 * (k_coef[i] + k_coef[low])
    holds_high = _face_friction(i, high, terrain, static_friction) * mass_high
    holds_low = _face_friction(i, low, terrain, static_friction) * mass_low
    least_high = _least_push(
        c_high, g_high, k_low if held_high else min(k_low, k_face_high),
        k_high if held_high else k_face_high,
    )  # fmt: skip
    least_low = _least_push(
        c_low, g_low, k_low if held_low else min(k_low, k_face_low),
        k_high if held_low else k_face_low,
    )  # fmt: skip
    yields = (evolved_high & (least_high > holds_high)) | (evolved_low & (least_low > holds_low))
    # Along +axis, per unit mass; a face without mass drives nothing.
    scale_high = 1.0 / mass_high if mass_high > 0.0 else 0.0
    scale_low = -1.0 / mass_low if mass_low > 0.0 else 0.0
    weight_high = 0.5 if evolved_low else 1.0
    weight_low = 0.5 if evolved_high else 1.0
    weight_high = weight_high * scale_high if evolved_high else 0.0
    weight_low = weight_low * scale_low if evolved_low else 0.0
    supported = held_high & held_low
    along = _nearest_to_zero(
        weight_high * c_high + weight_low * c_low,
        weight_high * g_high + weight_low * g_low,
        k_low if supported else min(k_low, k_coef[i]),
        k_high if supported else k_coef[i],
    )  # fmt: skip
    along = along if (kind[high] != WALL) | (along < 0.0) else 0.0
    along = along if (kind[low] != WALL) | (along > 0.0) else 0.0
    return yields, along, _push_flags(i, high, p_i, p_high, g_high, holds_high, k_coef)


@nb.njit(inline="always", **_JIT)
def _may_be_held(i, thickness, u, v, kind, terrain, static_friction, film, dt):
    """True unless node ``i`` is certainly not held on any face by the sweep.

    :func:`_held` holds material of a static cell (which is at rest, see
    :func:`_slow`), of a stopped cell (velocity zero) and of a residual
    layer; a looped node holds the flags of the cell it copies, whose
    material may be held whatever the test says at the looped node itself.
    Dry nodes hold nothing.
    """
    stopped = (u[i] == 0.0) & (v[i] == 0.0)
    slow = _slow(i, u, v, terrain, static_friction, dt)
    return _held_anyway(i, thickness, kind, film) | ((thickness[i] > 0.0) & (stopped | slow))


@nb.njit(inline="always", **_JIT)
def _held_anyway(i, thickness, kind, film):
    """True if :func:`_may_be_held` is for node ``i`` whatever its velocity: a
    residual layer, or a wet looped node."""
    h = thickness[i]
    return (h > 0.0) & ((h <= film) | (kind[i] == LOOPED))


@nb.njit(inline="always", **_JIT)
def _moves(i, thickness, u, v, film, slow_bound):
    """True if node ``i``, thicker than the film, is neither slow nor stopped,
    known from its velocity alone.

    ``slow_bound`` bounds ``(dt mu_0 N)^2`` of every node (see
    :func:`mark_static`): ``u^2 + v^2`` above it leaves :func:`_slow` False,
    whose sum only adds ``w^2`` to it, and the velocity not zero. Residual
    layers count too: the rest test neither rests nor stops them.
    """
    return (thickness[i] <= film) | (u[i] * u[i] + v[i] * v[i] > slow_bound)


@nb.njit(**_PAR)
def mark_static(
    segments, n_cols, dx, dy, thickness, u, v, kx, ky, kind, terrain, bed, face_gravity_x,
    face_gravity_y, face_nu_x, face_nu_y, static_friction, k_rest, film, wb, dt, slow_bound,
    moving_rows, previous, static,
):  # fmt: skip
    """Flag the segments' cells that friction holds at rest; returns their number.

    ``static`` gets the :data:`STATIC` flag and, for the faces above each
    node, the flags of :func:`_axis_drive` (those of the y-face shifted by
    :data:`Y_FLAGS`). The face flags are those the sweep reads: they are
    set in the rows where a side of a face may be held (see
    :func:`_may_be_held`), and left clear in the others, where no face has
    a held side and :func:`_face_flux` ignores them.

    A wet evolved cell *at rest* (thicker than the film, and slower than
    the speed ``dt mu_0 N`` that static friction takes from it in a step
    ``dt``, the last step's, so that friction stops it within the step
    unless something drives it) is *static* unless the material between it
    and a neighbour is driven out of it across their face harder than the
    bed's static friction can hold (the interface yield test of George &
    Iverson 2014, D-Claw), or the cell as a whole is (the driving
    accelerations of its faces combined along both axes exceed ``mu_0 N``),
    for every admissible lateral stress (see :func:`_axis_drive`). A static
    cell sends nothing across its faces (see :func:`_face_flux`) and stays
    at rest: what would set it moving is held by friction.

    ``k_rest`` holds the closure's limits at rest (shape ``(2, 1)`` or ``(2,
    n_nodes)``; ``(2, 0)``: the closure's coefficients ``kx``, ``ky``
    themselves). Which neighbours at rest are held is known only once the
    cells are flagged: a pass reads the ``previous`` pass's flags (of this
    stage, or of the stage before) and flags only cells that may be held
    (see :func:`_eligible`), so that the held cells shrink, pass after
    pass, to a set that holds itself; the solver makes passes until the
    flags do not change. The test reads the state and the terrain only, so it is
    made before the sweep of a stage.

    ``slow_bound`` is at least ``(dt mu_0 N)^2`` at every node (inf where no
    bound is known): rows whose nodes all move faster than that, or are
    residual layers, are flagged from their thickness, velocity and kind
    alone (see :func:`_moves`). ``moving_rows`` (one per raster row, or
    empty for none) are the rows in which :func:`combine_stage` found every
    node of this state to be so for this ``slow_bound``, and none held
    anyway: segments whose rows it vouches for are flagged without reading
    the state.
    """
    count = 0
    nc = np.uintp(n_cols)
    for s in nb.prange(segments.shape[0]):
        first, stop = segment_bounds(segments, s)
        if _rows_move(first, stop, nc, moving_rows):
            # What the quick pass of _mark_range would find, known already.
            for i in range(first, stop):
                static[i] = 0
            continue
        count += _mark_range(
            first, stop, nc, dx, dy, thickness, u, v, kx, ky, kind, terrain, bed,
            face_gravity_x, face_gravity_y, face_nu_x, face_nu_y, static_friction, k_rest, film,
            wb, dt, slow_bound, previous, static,
        )  # fmt: skip
    return count


@nb.njit(inline="always", **_JIT)
def _rows_move(first, stop, nc, moving_rows):
    """True if :func:`combine_stage` found every node of the rows that
    :func:`_mark_range` reads for the nodes ``first <= i < stop`` (``i``,
    ``i + n_cols`` and ``stop``) to move and none held anyway."""
    if moving_rows.size == 0:
        return False
    last = (stop + nc - _ONE) // nc
    if last >= moving_rows.size:
        return False
    every = True
    for row in range(first // nc, last + _ONE):
        every &= moving_rows[row] != 0
    return every


@nb.njit(**_PART)
def _mark_range(
    first, stop, nc, dx, dy, thickness, u, v, kx, ky, kind, terrain, bed, face_gravity_x,
    face_gravity_y, face_nu_x, face_nu_y, static_friction, k_rest, film, wb, dt, slow_bound,
    previous, static,
):  # fmt: skip
    """The rest flags of the nodes ``first <= i < stop`` (see :func:`mark_static`); their
    number of static cells.

    A function of its own, called once per segment from the parallel loop,
    for compile time (see the module docstring).
    """
    # Three passes. The first flags every node as if friction did not hold
    # it and marks those at rest that it may hold (_TESTED); it has no
    # branches, so that it vectorises. The second adds the flags of the
    # faces above the nodes, if a side of one of them may be held: most rows
    # of a flow hold nothing, and there the sweep reads none (a face's push
    # flags matter only beside held material, see _face_flux), while they
    # take more than half the time of the test. The third tests the marked
    # nodes alone, if any: most nodes of a flow move, and most of the
    # region's halo is dry.
    holds = _may_be_held(stop, thickness, u, v, kind, terrain, static_friction, film, dt)
    any_tested = False
    # Most nodes of a flow move too fast for friction to stop them in a
    # step. Where every node of the rows that the first pass reads is known
    # to (_moves), it flags none of them and _may_be_held is _held_anyway:
    # a pass over four arrays instead of nine gives the same flags.
    moving = slow_bound < math.inf
    if moving:
        anyway = False
        for i in range(first, stop):
            static[i] = 0
            moving &= _moves(i, thickness, u, v, film, slow_bound) & _moves(
                i + nc, thickness, u, v, film, slow_bound
            )  # fmt: skip
            anyway |= _held_anyway(i, thickness, kind, film) | _held_anyway(
                i + nc, thickness, kind, film
            )  # fmt: skip
        holds |= anyway
    if not moving:
        for i in range(first, stop):
            h = thickness[i]
            slow = _slow(i, u, v, terrain, static_friction, dt)
            resting = (kind[i] == ACTIVE) & (h > film) & slow
            stopped = (h > film) & (u[i] == 0.0) & (v[i] == 0.0)
            tested = resting & _eligible(slow, previous[i])
            flags = (
                (RESTING if resting else 0) | (STOPPED if stopped else 0)
                | (_TESTED if tested else 0)
            )  # fmt: skip
            # Dry nodes hold nothing, and the faces above them need no flags
            # (see _face_flux: a dry side is never pushed into).
            static[i] = 0 if h <= 0.0 else flags
            any_tested |= tested
            holds |= _may_be_held(
                i, thickness, u, v, kind, terrain, static_friction, film, dt
            ) | _may_be_held(i + nc, thickness, u, v, kind, terrain, static_friction, film, dt)
    if holds:
        for i in range(first, stop):
            flags_x = _face_flags(
                i, _ONE, dx, thickness, kx, terrain, GRAVITY_X, bed, face_gravity_x,
                face_nu_x, static_friction, wb,
            )  # fmt: skip
            flags_y = _face_flags(
                i, nc, dy, thickness, ky, terrain, GRAVITY_Y, bed, face_gravity_y,
                face_nu_y, static_friction, wb,
            )  # fmt: skip
            faces = flags_x | (flags_y << Y_FLAGS)
            static[i] = static[i] | (0 if thickness[i] <= 0.0 else faces)
    count = 0
    if not any_tested:
        return count
    for i in range(first, stop):
        flags = static[i]
        if (flags & _TESTED) == 0:
            continue
        yields_x, a_x, _ = _axis_drive(
            i, _ONE, dx, thickness, u, v, u, kx, kind, terrain, GRAVITY_X, bed,
            face_gravity_x, face_nu_x, static_friction, k_rest, film, dt, previous, wb,
        )  # fmt: skip
        yields_y, a_y, _ = _axis_drive(
            i, nc, dy, thickness, u, v, v, ky, kind, terrain, GRAVITY_Y, bed,
            face_gravity_y, face_nu_y, static_friction, k_rest, film, dt, previous, wb,
        )  # fmt: skip
        holds = math.hypot(a_x, a_y) <= static_friction[i] * terrain[NORMAL_GRAVITY, i]
        is_static = holds & (not yields_x) & (not yields_y)
        static[i] = (STATIC if is_static else 0) | (flags & (_TESTED - 1))
        count += is_static
    return count


@nb.njit(**_PAR)
def combine_stage(
    segments, n_cols, keep, thickness_old, qx_old, qy_old, thickness_new, qx_new, qy_new,
    factor, static, kind, film, slow_bound, thickness, qx, qy, u, v, moving_segments,
    moving_rows,
):  # fmt: skip
    """``state = keep * old + (1 - keep) * (new with friction factor)``.

    ``keep`` is 0 for the first SSP-RK2 stage and 1/2 for the second. The
    velocities of the combined state go to ``u`` and ``v`` (and the
    momentum of residual layers is reset to zero, see :func:`_velocity`),
    so that the next stage and the hazard maps find them ready.

    Nodes that are not evolved hold no material: their state is set to zero
    (which it already is) rather than skipped, so that the loop has no
    branch and vectorises.

    Only the segments' nodes are combined. Returns the number of nodes that
    move (velocity not zero) in the combined state.

    For the rest test of the combined state (see :func:`mark_static`),
    ``moving_rows`` (one per raster row) is set to 1 for the rows whose
    every node, as stored, :func:`_moves` against ``slow_bound`` and is not
    :func:`_held_anyway`, and to 0 for the others; the nodes outside the
    segments are taken to be dry, as the active region keeps them.
    ``moving_segments`` (one per segment at least) is its scratch. Found
    here, where the state is in registers, the rows spare the test a pass
    over the state.
    """
    moving = 0
    for s in nb.prange(segments.shape[0]):
        first, stop = segment_bounds(segments, s)
        unknown = 0
        for i in range(first, stop):
            active = kind[i] == ACTIVE
            f = 0.0 if static[i] & STATIC else factor[i]
            # A cell that friction stops in the second stage stops at the end
            # of the step: averaging with the old momentum would only halve
            # it, step after step, and a deposit would never come to rest.
            still = 0.0 if keep > 0.0 and f == 0.0 else 1.0
            h = keep * thickness_old[i] + (1.0 - keep) * thickness_new[i]
            px = still * (keep * qx_old[i] + (1.0 - keep) * f * qx_new[i])
            py = still * (keep * qy_old[i] + (1.0 - keep) * f * qy_new[i])
            ui, vi, pxi, pyi = _velocity(h, px, py, film)
            thickness[i] = h if active else 0.0
            qx[i] = pxi if active else 0.0
            qy[i] = pyi if active else 0.0
            u[i] = ui if active else 0.0
            v[i] = vi if active else 0.0
            moving += active & ((ui != 0.0) | (vi != 0.0))
            # From the values as stored (rounded to the storage type), which
            # the rest test reads.
            unknown += not (
                _moves(i, thickness, u, v, film, slow_bound)
                & (not _held_anyway(i, thickness, kind, film))
            )  # fmt: skip
        moving_segments[s] = unknown == 0
    nc = np.uintp(n_cols)
    moving_rows[:] = 1
    for s in range(segments.shape[0]):
        first, stop = segment_bounds(segments, s)
        if first < stop:
            for row in range(first // nc, (stop - _ONE) // nc + _ONE):
                moving_rows[row] &= moving_segments[s]
    return moving


@nb.njit(**_PAR)
def update_peaks(
    segments, n_cols, time, thickness, u, v, terrain, kind, density, arrival_depth,
    max_depth, max_speed, max_pressure, max_momentum_flux, arrival_time, row_energy,
    row_movement,
):  # fmt: skip
    """Running hazard maps at the segments' nodes (bed-normal depth h = c H), and row totals.

    The speed, pressure and momentum-flux maps count only material deeper
    than ``arrival_depth``: thinner films carry no hazard, and their
    velocities ``q / H`` (of a small momentum over a small thickness) can
    flash to hundreds of m/s at the sharp edge of a fresh release.

    ``row_energy`` and ``row_movement`` (one entry per raster row) take the
    row's ``sum H |U|^2`` and ``sum H |U|`` over all its material, each
    summed in node order: a dry node adds an exact zero, so the totals do
    not depend on how far the segment reaches beyond the material, nor on
    the threads. Each segment lies in one row, and no row has two (see
    :mod:`.region`); entries of rows without a segment are left as they are.
    """
    for s in nb.prange(segments.shape[0]):
        first, stop = segment_bounds(segments, s)
        energy = 0.0
        movement = 0.0
        for i in range(first, stop):
            if kind[i] != ACTIVE:
                continue
            depth = terrain[COSINE, i] * thickness[i]
            ui = u[i]
            vi = v[i]
            w = ui * terrain[SLOPE_X, i] + vi * terrain[SLOPE_Y, i]
            moving2 = ui * ui + vi * vi + w * w
            energy += thickness[i] * moving2
            movement += thickness[i] * math.sqrt(moving2)
            speed2 = moving2 if depth > arrival_depth else 0.0
            max_depth[i] = max(max_depth[i], depth)
            max_speed[i] = max(max_speed[i], math.sqrt(speed2))
            max_pressure[i] = max(max_pressure[i], density * speed2)
            max_momentum_flux[i] = max(max_momentum_flux[i], depth * speed2)
            if depth > arrival_depth and np.isnan(arrival_time[i]):
                arrival_time[i] = time
        row = segments[s, 0] // n_cols
        row_energy[row] = energy
        row_movement[row] = movement


@nb.njit(cache=True, nogil=True)
def fill_looped(ghosts, partners, values):
    """Copy each partner cell's value into its looped boundary node.

    A looped node on one edge of the raster stands for the cell next to the
    opposite edge (Landlab's periodic boundaries). Its copy of the state
    feeds the face flux to its inner neighbour, while the limited
    differences next to it are first order on both sides of the seam, so
    that the two copies of each seam face carry the same flux and mass is
    conserved.
    """
    for k in range(ghosts.size):
        values[ghosts[k]] = values[partners[k]]


@nb.njit(inline="always", **_JIT)
def _upwind_change(values, i, stride, spacing, velocity, low_usable, high_usable):
    """``-velocity d(values)/dx`` by first-order upwinding; 0 from an unusable side."""
    low = values[i] - values[i - stride] if low_usable else 0.0
    high = values[i + stride] - values[i] if high_usable else 0.0
    return -(max(velocity, 0.0) * low + min(velocity, 0.0) * high) / spacing


@nb.njit(**_PAR)
def carry_coefficients(segments, n_cols, dx, dy, dt, thickness, u, v, kind, film, kx, ky, moved):
    """Move carried earth-pressure coefficients with the flow for one step.

    ``dK/dt + u . grad K = 0`` by first-order upwinding from wet evolved
    neighbours (stable for the CFL step, whose Courant number is at most
    1/2); dry nodes are reset to 1, the state of material at rest. The
    values are computed into ``moved`` (shape ``(2, n_nodes)``) and then
    copied, so that every node sees its neighbours' old values.
    """
    nc = np.uintp(n_cols)
    for s in nb.prange(segments.shape[0]):
        first, stop = segment_bounds(segments, s)
        for i in range(first, stop):
            west = _wet(i - _ONE, thickness, kind, film)
            east = _wet(i + _ONE, thickness, kind, film)
            south = _wet(i - nc, thickness, kind, film)
            north = _wet(i + nc, thickness, kind, film)
            wet = _wet(i, thickness, kind, film)
            for row in range(2):
                k = kx if row == 0 else ky
                change = _upwind_change(k, i, _ONE, dx, u[i], west, east) + _upwind_change(
                    k, i, nc, dy, v[i], south, north
                )
                moved[row, i] = k[i] + dt * change if wet else 1.0
    for s in nb.prange(segments.shape[0]):
        first, stop = segment_bounds(segments, s)
        for i in range(first, stop):
            kx[i] = moved[0, i]
            ky[i] = moved[1, i]
