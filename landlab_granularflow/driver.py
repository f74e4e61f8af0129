"""Advance a ``ShallowGranularFlow`` component to a sequence of output times.

:func:`advance` is the one loop that steps a run from one output time to
the next: :meth:`Recorder.run <landlab_granularflow.io.Recorder.run>`,
:func:`landlab_granularflow.runner.run` and the members of an ensemble
(:func:`landlab_granularflow.ensemble.execution.run_member`) all call it.
It lands the component's clock exactly on each output time, calls a
callback there (a recorder's ``record``, say), and ends early once nothing
moves.

Landing exactly on a time
-------------------------
``run_one_step(dt)`` adds ``dt`` to the component's clock, and the sum
``now + (t - now)`` is rounded: it may end an ulp short of ``t`` or past
it. Once the clock is within a factor of two of ``t`` the difference
``t - now`` is exact (Sterbenz's lemma) and so is the sum, so a step that
ends short is followed by a second, tiny one that lands on ``t``. A first
step whose sum would pass ``t`` is made one ulp shorter, to end short of
it. Output times computed as ``t0 + k * interval`` therefore stay free of
the drift that summing steps would bring.

Examples
--------
A steep pile on flat ground spreads and stops; the run ends at the first
output time at which nothing moves, and a recorder takes a frame at every
output time reached:

>>> import numpy as np
>>> from landlab import RasterModelGrid
>>> from landlab_granularflow import Recorder, ShallowGranularFlow
>>> grid = RasterModelGrid((12, 12), xy_spacing=1.0)
>>> _ = grid.add_zeros("topographic__elevation", at="node")
>>> h = grid.add_zeros("granular_flow__depth", at="node")
>>> r = np.hypot(grid.x_of_node - 5.5, grid.y_of_node - 5.5)
>>> h[:] = np.where(r < 3.0, 3.0 - r, 0.0)
>>> flow = ShallowGranularFlow(grid, rheology="hydraulic", basal_friction_angle=30.0)
>>> recorder = Recorder(flow)
>>> advance(flow, [0.25, 0.5, 0.75, 1.0, 1.25, 1.5], callback=recorder.record)
0.75
>>> recorder.times.tolist()
[0.0, 0.25, 0.5, 0.75]
>>> flow.at_rest, bool(0.5 < flow.came_to_rest <= 0.75)
(True, True)
"""

import math

import numpy as np


def advance(flow, times, *, callback=None, stop_at_rest=True):
    """Advance ``flow`` to each of ``times`` in turn, calling ``callback`` at each.

    Parameters
    ----------
    flow : ShallowGranularFlow
        The component.
    times : sequence of float
        Output times, s of simulated time since the component was made:
        finite, increasing, and none before the component's time (a time
        equal to it is reached without a step). The component's clock reads
        each of them exactly once it is reached (see "Landing exactly on a
        time" in the module docstring).
    callback : callable, optional
        Called with no arguments at each output time reached, in order, once
        the component is there.
    stop_at_rest : bool, optional
        End at the first output time at which the component is at rest
        (``flow.at_rest``; it came to rest, ``flow.came_to_rest``, during
        the step to that time): its callback is the last. A component at
        rest from the start is not stepped.

    Returns
    -------
    float
        The component's time at the end: the last output time reached.

    Raises
    ------
    ValueError
        If an output time is not finite, is negative, does not come after
        the one before it, or the first one is before the component's time;
        the component is not stepped.
    """
    times = _checked_times(times, flow.elapsed_time)
    for time in times:
        if stop_at_rest and flow.at_rest:
            break
        _step_to(flow, time)
        if callback is not None:
            callback()
    return flow.elapsed_time


def _checked_times(times, now):
    values = np.array([float(time) for time in times], dtype=float)
    bad = values[~np.isfinite(values) | (values < 0.0)]
    if bad.size:
        raise ValueError(
            f"output times must be finite, non-negative numbers of seconds (got {float(bad[0])!r})"
        )
    steps = np.flatnonzero(np.diff(values) <= 0.0)
    if steps.size:
        first, second = values[steps[0]], values[steps[0] + 1]
        raise ValueError(
            f"output times must increase (got {float(second)!r} s after {float(first)!r} s)"
        )
    if values.size and values[0] < now:
        raise ValueError(
            f"the first output time ({float(values[0])!r} s) is before the component's "
            f"time ({now!r} s)"
        )
    return values.tolist()


def _step_to(flow, target):
    """Step the component so that its clock reads exactly ``target``."""
    now = flow.elapsed_time
    if now == target:
        return
    dt = target - now
    if now + dt > target:
        # The clock cannot be stepped back: end one ulp short instead.
        dt = math.nextafter(dt, 0.0)
    flow.run_one_step(dt)
    if flow.elapsed_time != target:
        # The difference of two close floats is exact (Sterbenz), so the
        # second step lands on the target.
        flow.run_one_step(target - flow.elapsed_time)
