"""The rest test of a stage: the passes that flag the cells friction holds at rest.

A *static* cell is a cell at rest (slower than the speed that static
friction ``mu_0 N`` takes from it in one step) for which some lateral
stress between the closure's limits at rest (``K_act`` and ``K_pas`` for
Savage-Hutter, ``K = 1`` for the hydraulic closure) balances gravity
and the pressures of its neighbours on every face and on the cell as a
whole within static friction: a Coulomb material at rest carries any
statically admissible stress (Savage & Hutter 1989; the yield test of
an interface as in George & Iverson 2014). A static cell sends nothing
across its faces and its momentum is set to zero; a moving neighbour's
material enters it upwind, and each side of such a face feels its own
pressure. This is what keeps the edge of a pile at rest on a flank
steeper than the friction angle: the centred (Rusanov) flux of a face
between a pile and a thin moving edge would carry material up the
flank, out of the pile, for ever. For the same reason material at rest
that a neighbour flows into takes that flow in upwind on that face, held
or not.

The test cannot stop what must move: a cell is static only if friction
alone would stop it within the step and no admissible stress drives it
past static friction; material driven harder than that, for every
admissible stress, is advanced by the plain scheme. On a plane steeper
than the friction angle no cell is ever static, so the sliding layer
accelerates as ``g (sin theta - mu cos theta)``, and a dam breaks as
without the test wherever its pressure exceeds friction.

:func:`._kernels.mark_static` decides, cell by cell, whether friction holds
a cell at rest, reading the flags of the pass before; this module keeps the
flags and the static friction coefficients of the basal law that the test
reads, and repeats the passes until the flags settle.
"""

import math
from dataclasses import replace

import numpy as np

from . import _kernels as kernels
from .region import every_node
from .region import fill_segments

#: Most passes of the rest test in a stage (see :meth:`RestTest.mark`).
#: After the first, each pass only removes cells, so the passes end once the
#: flags settle; a release at rest whose rear is held by cells that cannot
#: hold themselves takes two passes per cell of it.
MAX_REST_PASSES = 1000


class RestTest:
    """The flags of the cells that friction holds at rest, and what the test reads.

    Parameters
    ----------
    n_nodes : int
        Number of nodes.
    n_rows : int
        Number of raster rows (the active region has at most one segment
        per row).
    rest_range : ndarray of float, shape (2, m), or None
        :meth:`EarthPressure.rest_range` of the closure: the coefficients a
        mass at rest may take.
    dtype : numpy dtype
        Storage of the static friction coefficients.

    Attributes
    ----------
    static : ndarray of uint8, shape (n_nodes,)
        1 where the last pass holds the cell at rest.
    moving_rows : ndarray of uint8, shape (n_rows,)
        The rows that :func:`.kernels.combine_stage` found to move, and
        ``moving_segments`` its scratch (see :meth:`found_moving_rows`).
    """

    def __init__(self, n_nodes, n_rows, rest_range, dtype):
        # No columns: the closure's own coefficients (see kernels.mark_static).
        self._k_rest = np.ascontiguousarray(
            np.zeros((2, 0)) if rest_range is None else np.atleast_2d(rest_range), dtype=float
        )
        # Static friction coefficients of the basal law, for the yield test
        # of material at rest (filled once if the law's do not change).
        self._static_friction = np.zeros(n_nodes, dtype=dtype)
        self._static_friction_known = False
        # The largest |mu_0| and |N| of any node, for the bound of the speed
        # that friction stops in a step (see mark); None until asked.
        self._friction_bounds = None
        self.static = np.zeros(n_nodes, dtype=np.uint8)
        # The flags of the pass before, which each pass reads.
        self._previous = np.zeros(n_nodes, dtype=np.uint8)
        self.moving_rows = np.zeros(n_rows, dtype=np.uint8)
        self.moving_segments = np.zeros(n_rows, dtype=np.uint8)
        # What moving_rows holds for: the thickness array of the state, the
        # film thickness and the bound; None if for no state.
        self._moving_rows_of = None

    def forget(self):
        """No cell is held: any cell at rest may be held again."""
        self.static.fill(0)
        self._previous.fill(0)
        self.forget_moving_rows()

    def forget_moving_rows(self):
        """The state or the node kinds changed since :meth:`found_moving_rows`."""
        self._moving_rows_of = None

    def found_moving_rows(self, thickness, film_thickness, slow_bound, looped):
        """:func:`.kernels.combine_stage` has just set :attr:`moving_rows` for
        the state of ``thickness``, ``film_thickness`` and ``slow_bound``.

        A pass of :meth:`mark` reads them if it tests that state with that
        film thickness and bound, and nothing but the combination wrote the
        state, the velocities or the node kinds in between (the solver calls
        :meth:`forget_moving_rows` when anything else does). The
        combination takes the nodes outside its segments to be dry, as the
        active region keeps them, and dry nodes to move: the rows are kept
        for no state of a negative film thickness, under which dry nodes do
        not move, nor on a raster with looped nodes (``looped`` as
        :meth:`mark` takes it), whose copies of the state the combination
        does not see.
        """
        holds = film_thickness >= 0.0 and not looped[0].size
        self._moving_rows_of = (thickness, film_thickness, slow_bound) if holds else None

    def slow_bound(self, last_step):
        """The bound of ``(dt mu_0 N)^2`` at every node that :meth:`mark`
        tests against after a step of ``last_step`` s (inf if none is known
        yet)."""
        if self._friction_bounds is None:
            return math.inf
        # No node's dt mu_0 N exceeds it in magnitude: rounding keeps the
        # order of its operands, so the product of the bounds, in the order
        # in which kernels._slow multiplies, bounds each node's product.
        largest_friction, largest_gravity = self._friction_bounds
        stop_speed = abs(last_step) * largest_friction * largest_gravity
        return stop_speed * stop_speed

    def forget_static_friction(self):
        """The bed changed: ask the basal law for its coefficients again."""
        self._static_friction_known = False

    def mark(self, segments, raster, state, bed, settings, looped, fresh):
        """Flag the cells that friction holds at rest (see kernels.mark_static).

        Passes until the number of static cells does not change; each
        reads the flags of the pass before. With ``fresh`` (the first stage
        of a step) the first pass starts from no flags, so that any cell at
        rest may be held again; otherwise from the last stage's.

        Parameters
        ----------
        segments : ndarray of int, shape (n_segments, 2)
            The active region.
        raster : tuple
            ``(n_cols, dx, dy)``.
        state : tuple of ndarray
            ``(thickness, u, v, kx, ky)``: the vertical thickness of the
            state, its velocities and its earth-pressure coefficients.
        bed : tuple of ndarray
            ``(kind, *terrain_arrays)``: the node kinds and what the sweep
            reads of the terrain (see :func:`.geometry.sweep_terrain`).
        settings : tuple
            ``(film_thickness, well_balanced, last_step)``.
        looped : tuple of ndarray
            ``(ghosts, partners)`` of :func:`.layout.looped_partners`.
        fresh : bool
            True for the first stage of a step.
        """
        if fresh:
            fill_segments(self.static, 0, segments)
        if self._friction_bounds is None:
            normal_gravity = bed[1][kernels.NORMAL_GRAVITY, : self._static_friction.size]
            self._friction_bounds = (_largest(self._static_friction), _largest(normal_gravity))
        slow_bound = self.slow_bound(settings[2])
        known = self._moving_rows_of
        vouched = (
            known is not None and known[0] is state[0] and known[1:] == (settings[0], slow_bound)
        )
        moving_rows = self.moving_rows if vouched else self.moving_rows[:0]
        count = None
        for _ in range(MAX_REST_PASSES):
            self.static, self._previous = self._previous, self.static
            last, count = count, kernels.mark_static(
                segments, *raster, *state, *bed, self._static_friction, self._k_rest, *settings,
                slow_bound, moving_rows, self._previous, self.static,
            )  # fmt: skip
            if looped[0].size:
                kernels.fill_looped(*looped, self.static)
            if count == last or count == 0:
                break

    def update_static_friction(self, basal_friction, inputs, looped):
        """The basal law's static friction coefficients for a stage's :class:`.LawInputs`.

        Laws whose coefficients do not depend on the thickness are asked
        once, for every node; the others before every sweep, for the region
        of ``inputs``. Does nothing while the coefficients are known.
        """
        if self._static_friction_known:
            return
        varies = basal_friction.static_friction_varies
        if not varies:
            inputs = replace(inputs, segments=every_node(self._static_friction.size))
        basal_friction.static_friction(inputs, self._static_friction)
        if looped[0].size:
            kernels.fill_looped(*looped, self._static_friction)
        self._static_friction_known = not varies
        # Coefficients asked again every stage go without the bound: finding
        # it would take a pass of its own each time.
        self._friction_bounds = (math.inf, math.inf) if varies else None


def _largest(values):
    """The largest magnitude of ``values`` that is not NaN (0 if none).

    A NaN coefficient makes no node slow (see kernels._slow), so the bound
    need not hold for it.
    """
    return float(np.fmax.reduce(np.abs(values), initial=0.0))
