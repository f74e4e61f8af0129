"""Advance a ``ShallowGranularFlow`` component to a sequence of output times.

:func:`advance` is the one loop that steps a run from one output time to
the next: :meth:`Recorder.run <landlab_granularflow.io.Recorder.run>`,
:func:`landlab_granularflow.runner.run` and the members of an ensemble
(:func:`landlab_granularflow.ensemble.execution.run_member`) all call it.
It lands the component's clock exactly on each output time, calls a
callback there (a recorder's ``record``, say), and ends early at the
internal step after which a stop criterion holds
(:class:`~landlab_granularflow.stopping.StopCriteria`: rest, or the
kinetic energy or the momentum below a fraction of its peak).

Landing exactly on a time
-------------------------
``run_one_step(dt)`` adds ``dt`` to the component's clock, and the sum
``now + (t - now)`` is rounded: it may end an ulp short of ``t`` or past
it. Once the clock is within a factor of two of ``t`` the difference
``t - now`` is exact (Sterbenz's lemma) and so is the sum, so a step that
ends short is followed by a second, tiny one that lands on ``t``. A first
step whose sum would pass ``t`` is made one ulp shorter, to end short of
it. Output times computed as ``t0 + k * interval`` therefore stay free of
the drift that summing steps would bring; :func:`output_times` makes them.

Examples
--------
A steep pile on flat ground spreads and stops; the run ends at the step
after which nothing moves, between two output times, and a recorder takes
a frame at every output time reached and at that end:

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
>>> end = advance(flow, [0.25, 0.5, 0.75, 1.0, 1.25, 1.5], callback=recorder.record)
>>> recorder.times.tolist()[:3], bool(recorder.times[-1] == end), recorder.times.size
([0.0, 0.25, 0.5], True, 4)
>>> flow.at_rest, bool(end == flow.came_to_rest), bool(0.5 < end < 0.75)
(True, True, True)
"""

import math

import numpy as np

from .stopping import StopCriteria

#: The criteria :func:`advance` ends a run on by default.
DEFAULT_STOP = StopCriteria()


def advance(flow, times, *, callback=None, stop=DEFAULT_STOP):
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
        the component is there, and once more where a criterion of ``stop``
        ended the run between two of them.
    stop : StopCriteria or None, optional
        End at the first internal step after which one of these criteria
        holds (default: rest, or the kinetic energy below 1 % of its peak);
        the clock then reads that step's end, ``stop.reason(flow)`` names
        the criterion, and the callback is called there. A component that
        meets one at the start is not stepped. None: run to the last time.

    Returns
    -------
    float
        The component's time at the end: the last output time reached, or
        the time at which a criterion ended the run.

    Raises
    ------
    ValueError
        If an output time is not finite, is negative, does not come after
        the one before it, or the first one is before the component's time;
        the component is not stepped.
    """
    times = _checked_times(times, flow.elapsed_time)
    until = None if stop is None else (lambda: stop.reason(flow) is not None)
    for time in times:
        if until is not None and until():
            break
        _step_to(flow, time, until)
        if callback is not None:
            callback()
        if flow.elapsed_time != time:
            break  # a criterion ended the run
    return flow.elapsed_time


def output_times(end, interval, *, start=0.0, now=None, first=1):
    """The times a run to ``end`` stops at: its output times, then ``end``.

    The output times ``start + k * interval``, ``k >= first``, that come
    after ``now`` and not after ``end``, then ``end`` itself unless it is
    one of them. Each is computed from ``k``, not summed. An ``end`` within
    1e-9 intervals of an output time is moved onto it (see
    :func:`snapped_end`), so that an end of 0.3 s with an interval of
    0.1 s is the output time ``3 * 0.1``.

    Parameters
    ----------
    end : float
        Simulated time at which the run ends, s.
    interval : float or None
        Output interval, s; None: no output time before the end.
    start : float, optional
        Time of output time 0, s.
    now : float, optional
        The component's time, s (default ``start``): no time at or before
        it is returned.
    first : int, optional
        Index ``k`` of the first output time that may be returned.

    Returns
    -------
    list of float
        Increasing times, s, for :func:`advance`.

    Examples
    --------
    >>> output_times(0.3, 0.1), output_times(0.25, 0.1)
    ([0.1, 0.2, 0.30000000000000004], [0.1, 0.2, 0.25])
    >>> output_times(0.25, None), output_times(1.0, 0.5, start=2.0, now=2.5)
    ([0.25], [])
    """
    now = start if now is None else now
    end = snapped_end(end, interval, start)
    times = []
    k = first
    while interval is not None and start + k * interval <= end:
        time = start + k * interval
        if time > now:
            times.append(time)
        k += 1
    if end > now and times[-1:] != [end]:
        times.append(end)
    return times


def snapped_end(end, interval, start=0.0):
    """``end``, moved onto the output time ``start + k * interval`` within 1e-9 intervals of it.

    ``end`` itself if no output time is that close, or ``interval`` is None.

    Examples
    --------
    >>> snapped_end(0.3, 0.1), snapped_end(0.3000001, 0.1)
    (0.30000000000000004, 0.3000001)
    """
    if interval is None:
        return end
    nearest = start + round((end - start) / interval) * interval
    return nearest if abs(nearest - end) <= 1e-9 * interval else end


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


def _step_to(flow, target, until=None):
    """Step the component so that its clock reads exactly ``target``, unless ``until()`` holds."""
    now = flow.elapsed_time
    if now == target:
        return
    dt = target - now
    if now + dt > target:
        # The clock cannot be stepped back: end one ulp short instead.
        dt = math.nextafter(dt, 0.0)
    flow.run_one_step(dt, until=until)
    if flow.elapsed_time != target and not (until is not None and until()):
        # The difference of two close floats is exact (Sterbenz), so the
        # second step lands on the target.
        flow.run_one_step(target - flow.elapsed_time, until=until)
