"""Throughput of the full second-order step, in cell-updates per second.

Usage::

    python benchmarks/throughput.py [--size 1000] [--steps 10] [--repeats 5]
                                    [--threads 1,2] [--per-call]

The case is a ``size x size`` :class:`~landlab.RasterModelGrid` (1 m
spacing) in DEM mode: a plane ``z = -0.5 x`` sloping along x, 1 m of
material plus a smooth Gaussian bump on every core node, so that the whole
domain is wet and flowing (Savage-Hutter earth pressure, 20 degree Coulomb
friction). For each thread count the script

1. compiles (or loads from the numba cache) every kernel with one short
   ``run_one_step``, not timed;
2. times ``run_one_step(steps * calc_time_step())`` (about ``steps``
   internal SSP-RK2 steps; the exact number is read from
   :attr:`ShallowGranularFlow.substeps`);
3. right after, times ``steps`` passes of a minimal *baseline* on the same
   grid and threads: a first-order Rusanov shallow-water update written
   below, one pass per step, the cheapest kernel that still reads every
   node's neighbours and writes a new state;

and repeats 2-3 ``repeats`` times. With ``--per-call`` it then measures
what a model loop pays for calling :meth:`ShallowGranularFlow.run_one_step`
with a ``dt`` of one internal step (see :func:`per_call_cost`), on this case
and on a ``4 size x 4 size`` DEM with a small release, each with the
option ``driver_edits`` at ``"anywhere"`` (the default: every call
compares the whole grid with the solver) and at ``"none"``. A cell-update is one node advanced by
one full step, so a rate is ``n_nodes * steps / wall time`` (compile time
excluded). The machine this runs on is usually shared, and a neighbour's
load slows a repeat by as much as a third: the script reports the fastest
repeat (as :mod:`timeit` advises, the least disturbed one says most about
the code), the median beside it, and the median of each repeat's ratio of
the step rate to the baseline measured next to it, the steadier figure.
"""

import argparse
import math
import os
import statistics
import sys
import time

import numba as nb
import numpy as np
from landlab import RasterModelGrid

from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.options import DRIVER_EDITS

GRAVITY = 9.81


def build_case(size, dtype="float64", driver_edits="anywhere"):
    """The benchmark grid and component, ready to run."""
    grid = RasterModelGrid((size, size), xy_spacing=1.0)
    x, y = grid.x_of_node, grid.y_of_node
    grid.add_field("topographic__elevation", -0.5 * x, at="node")
    centre = 0.5 * (size - 1)
    width = 0.1 * size
    depth = grid.add_zeros("granular_flow__depth", at="node")
    core = grid.core_nodes
    depth[core] = 1.0 + 0.5 * np.exp(
        -((x[core] - centre) ** 2 + (y[core] - centre) ** 2) / (2.0 * width**2)
    )
    flow = ShallowGranularFlow(
        grid,
        rheology="savage_hutter",
        basal_friction_angle=20.0,
        reference_slope=None,
        options={"dtype": dtype, "driver_edits": driver_edits},
    )
    return grid, flow


# -- baseline ---------------------------------------------------------------


@nb.njit(inline="always", cache=True)
def _rusanov(h_l, qn_l, qt_l, h_r, qn_r, qt_r):
    """First-order Rusanov flux of the shallow-water equations (g = 9.81)."""
    un_l = qn_l / h_l if h_l > 0.0 else 0.0
    ut_l = qt_l / h_l if h_l > 0.0 else 0.0
    un_r = qn_r / h_r if h_r > 0.0 else 0.0
    ut_r = qt_r / h_r if h_r > 0.0 else 0.0
    speed = max(abs(un_l) + math.sqrt(GRAVITY * h_l), abs(un_r) + math.sqrt(GRAVITY * h_r))
    mass = 0.5 * (qn_l + qn_r) - 0.5 * speed * (h_r - h_l)
    mom_n = 0.5 * (
        qn_l * un_l + qn_r * un_r + 0.5 * GRAVITY * (h_l * h_l + h_r * h_r)
    ) - 0.5 * speed * (qn_r - qn_l)
    mom_t = 0.5 * (qn_l * ut_l + qn_r * ut_r) - 0.5 * speed * (qt_r - qt_l)
    return mass, mom_n, mom_t


@nb.njit(parallel=True, cache=True)
def baseline_step(n_cols, dt, h, qx, qy, h_new, qx_new, qy_new):
    """One forward-Euler pass of first-order Rusanov on the interior nodes.

    ``dt`` is in units of the (unit) node spacing.

    Each node computes its four face fluxes itself (no flux arrays), so this
    is a single sweep over memory: the floor against which the full
    second-order step is compared.
    """
    n_rows = h.size // n_cols
    for row in nb.prange(1, n_rows - 1):
        for i in range(row * n_cols + 1, (row + 1) * n_cols - 1):
            e_m, e_n, e_t = _rusanov(h[i], qx[i], qy[i], h[i + 1], qx[i + 1], qy[i + 1])
            w_m, w_n, w_t = _rusanov(h[i - 1], qx[i - 1], qy[i - 1], h[i], qx[i], qy[i])
            j = i + n_cols
            n_m, n_n, n_t = _rusanov(h[i], qy[i], qx[i], h[j], qy[j], qx[j])
            j = i - n_cols
            s_m, s_n, s_t = _rusanov(h[j], qy[j], qx[j], h[i], qy[i], qx[i])
            h_new[i] = h[i] - dt * (e_m - w_m + n_m - s_m)
            qx_new[i] = qx[i] - dt * (e_n - w_n + n_t - s_t)
            qy_new[i] = qy[i] - dt * (e_t - w_t + n_n - s_n)


class Baseline:
    """The baseline state (a copy of the benchmark's) and its timed passes."""

    def __init__(self, grid):
        self.n_cols = grid.shape[1]
        h = grid.at_node["granular_flow__depth"].copy()
        qx = h * grid.at_node["granular_flow__x_velocity"]
        qy = h * grid.at_node["granular_flow__y_velocity"]
        self.state = (h, qx, qy)
        self.other = (h.copy(), qx.copy(), qy.copy())
        self.dt = 0.1 / (math.sqrt(GRAVITY * h.max()) + 1.0)
        baseline_step(self.n_cols, self.dt, *self.state, *self.other)  # compile

    def rate(self, steps):
        """Cell-updates/s of ``steps`` passes."""
        start = time.perf_counter()
        for _ in range(steps):
            baseline_step(self.n_cols, self.dt, *self.state, *self.other)
            self.state, self.other = self.other, self.state
        return self.state[0].size * steps / (time.perf_counter() - start)


def measure(flow, baseline, n_nodes, steps, repeats):
    """Step rates (best, median), best baseline rate and median ratio of the repeats.

    Each repeat times the component, then the baseline, so that a ratio
    compares two rates measured a moment apart.
    """
    rates, bases, ratios, counts = [], [], [], []
    for _ in range(repeats):
        dt = flow.calc_time_step()  # the CFL step of the current state, not timed
        before = flow.substeps
        start = time.perf_counter()
        flow.run_one_step(steps * dt)
        wall = time.perf_counter() - start
        taken = flow.substeps - before
        rates.append(n_nodes * taken / wall)
        bases.append(baseline.rate(steps))
        ratios.append(rates[-1] / bases[-1])
        counts.append(taken)
    median = statistics.median
    return max(rates), median(rates), max(bases), median(ratios), counts


def build_small_release(size, dtype="float64", driver_edits="anywhere"):
    """A ``size x size`` plane (1 m spacing) with a release disc of radius 10 m."""
    grid = RasterModelGrid((size, size), xy_spacing=1.0)
    x, y = grid.x_of_node, grid.y_of_node
    grid.add_field("topographic__elevation", -0.5 * x, at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    centre = 0.25 * (size - 1)
    disc = np.hypot(x - centre, y - 0.5 * (size - 1)) < 10.0
    depth[disc & (grid.status_at_node == grid.BC_NODE_IS_CORE)] = 2.0
    return grid, ShallowGranularFlow(
        grid,
        rheology="savage_hutter",
        basal_friction_angle=20.0,
        options={"dtype": dtype, "driver_edits": driver_edits},
    )


def per_call_cost(flow, calls, repeats):
    """Median wall time of a one-step call over that of a step inside a long call.

    Each repeat first takes ``calls`` steps in one call of
    ``run_one_step(calls * dt)``, then ``calls`` calls of
    ``run_one_step(dt)``, with ``dt`` the CFL step asked for before each call
    (not timed), so that each call takes one step. The ratio compares the
    wall time per step of the two; 1 means a call costs what its step costs.
    """
    ratios = []
    for _ in range(repeats):
        dt = flow.calc_time_step()
        before = flow.substeps
        start = time.perf_counter()
        flow.run_one_step(calls * dt)
        long_call = (time.perf_counter() - start) / (flow.substeps - before)
        wall, before = 0.0, flow.substeps
        for _ in range(calls):
            dt = flow.calc_time_step()
            start = time.perf_counter()
            flow.run_one_step(dt)
            wall += time.perf_counter() - start
        ratios.append(wall / (flow.substeps - before) / long_call)
    return statistics.median(ratios), long_call


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", type=int, default=1000, help="grid rows = columns")
    parser.add_argument("--steps", type=int, default=10, help="full steps per repeat")
    parser.add_argument("--repeats", type=int, default=5, help="repeats")
    parser.add_argument("--threads", default="1,2", help="numba thread counts, comma separated")
    parser.add_argument("--dtype", default="float64", choices=["float64", "float32"],
                        help="storage precision of the solver")
    parser.add_argument("--per-call", action="store_true",
                        help="also measure the cost of one-step run_one_step calls")
    args = parser.parse_args(argv)
    threads = [int(t) for t in args.threads.split(",")]
    if max(threads) > nb.config.NUMBA_NUM_THREADS:
        sys.exit(f"at most {nb.config.NUMBA_NUM_THREADS} numba threads here")

    n_nodes = args.size * args.size
    print(
        f"grid {args.size} x {args.size} ({n_nodes:,} nodes), {args.steps} steps x "
        f"{args.repeats} repeats, {args.dtype}, nproc {os.cpu_count()}, numba {nb.__version__}"
    )
    rows = []
    for n_threads in threads:
        nb.set_num_threads(n_threads)
        grid, flow = build_case(args.size, args.dtype)
        start = time.perf_counter()
        flow.run_one_step(0.1 * flow.calc_time_step())  # compile, or load the cache
        warmup = time.perf_counter() - start
        baseline = Baseline(grid)
        rows.append(
            (n_threads, *measure(flow, baseline, n_nodes, args.steps, args.repeats), warmup)
        )

    print()
    print(
        f"{'threads':>7}  {'2nd-order step':>14}  {'median':>10}  {'baseline':>10}  "
        f"{'ratio':>6}  {'steps/repeat':>14}  {'warm-up s':>9}"
    )
    for n_threads, best, rate, base, ratio, counts, warmup in rows:
        print(
            f"{n_threads:>7}  {best / 1e6:>10.2f} M/s  {rate / 1e6:>6.2f} M/s  "
            f"{base / 1e6:>6.2f} M/s  {ratio:>6.3f}  {','.join(map(str, counts)):>14}  "
            f"{warmup:>9.2f}"
        )
    print(
        "(cell-updates per second: the fastest repeat, the median repeat and the fastest "
        "baseline; ratio = step / baseline, the median of the repeats; numba threading "
        f"layer {nb.threading_layer()})"
    )
    if args.per_call:
        print()
        print(
            f"{'case':>28}  {'driver_edits':>12}  {'threads':>7}  {'step s':>8}  "
            f"{'one-step call / step':>20}"
        )
        cases = (
            (f"fully wet {args.size}^2", build_case, args.size),
            (f"{4 * args.size}^2, 10 m release", build_small_release, 4 * args.size),
        )
        for n_threads in threads:
            nb.set_num_threads(n_threads)
            for name, build, size in cases:
                for edits in DRIVER_EDITS:
                    flow = build(size, args.dtype, edits)[1]
                    flow.run_one_step(0.1 * flow.calc_time_step())  # compile, or load the cache
                    ratio, step = per_call_cost(flow, args.steps, args.repeats)
                    print(
                        f"{name:>28}  {edits:>12}  {n_threads:>7}  {step:>8.4f}  {ratio:>20.3f}"
                    )
                    del flow  # before the next grid: a 4000^2 case holds some 2 GB


if __name__ == "__main__":
    main()
