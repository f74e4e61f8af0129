"""The driver lands on every output time, calls back there, stops at rest, refuses bad times."""

import math

import numpy as np
import pytest
from landlab import RasterModelGrid

from landlab_granularflow import Recorder
from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.driver import advance
from landlab_granularflow.stopping import StopCriteria
from tests.test_resume import slope_flow  # a block sliding on a walled slope: it moves for seconds


def pile_flow():
    """A steep pile on flat ground with high friction: it comes to rest within 1 s."""
    grid = RasterModelGrid((12, 12), xy_spacing=1.0)
    grid.add_zeros("topographic__elevation", at="node")
    depth = grid.add_zeros("granular_flow__depth", at="node")
    r = np.hypot(grid.x_of_node - 5.5, grid.y_of_node - 5.5)
    depth[:] = np.where(r < 3.0, 3.0 - r, 0.0)
    return ShallowGranularFlow(grid, rheology="hydraulic", basal_friction_angle=30.0)


def test_the_clock_lands_exactly_on_each_output_time_and_calls_back_there():
    flow = slope_flow()
    times = [k * 0.1 for k in range(1, 8)]  # 3 * 0.1 is 0.30000000000000004, not 0.3
    seen = []
    end = advance(flow, times, callback=lambda: seen.append(flow.elapsed_time))
    assert seen == times  # once per output time, in order, each exactly
    assert end == flow.elapsed_time == times[-1]
    assert flow.total_volume > 0.0 and not flow.at_rest


def test_a_step_whose_sum_rounds_past_the_target_still_lands_on_it():
    flow = slope_flow()
    flow.run_one_step(0.3)
    assert 0.3 + (0.9 - 0.3) > 0.9  # a single step of 0.9 - 0.3 would end past 0.9
    advance(flow, [0.9])
    assert flow.elapsed_time == 0.9


def test_the_steps_are_those_of_run_one_step_to_each_time():
    by_hand, driven = slope_flow(), slope_flow()
    for dt in (0.25, 0.25, 0.5):
        by_hand.run_one_step(dt)
    advance(driven, [0.25, 0.5, 1.0])
    for name in ("granular_flow__depth", "granular_flow__x_velocity", "granular_flow__max_speed"):
        expected = by_hand.grid.at_node[name]
        assert driven.grid.at_node[name].tobytes() == expected.tobytes(), name
    assert driven.substeps == by_hand.substeps


def test_a_time_equal_to_the_components_is_reached_without_a_step():
    flow = slope_flow()
    flow.run_one_step(0.5)
    substeps = flow.substeps
    calls = []
    assert advance(flow, [0.5], callback=lambda: calls.append(flow.elapsed_time)) == 0.5
    assert calls == [0.5] and flow.substeps == substeps


def test_the_run_ends_at_the_step_it_comes_to_rest_between_output_times():
    flow = pile_flow()
    times = [0.25 * k for k in range(1, 9)]
    seen = []
    end = advance(flow, times, callback=lambda: seen.append(flow.elapsed_time))
    assert flow.at_rest and StopCriteria().reason(flow) == "rest"
    assert end == flow.came_to_rest == flow.elapsed_time
    assert 0.5 < end < 0.75
    assert seen == [0.25, 0.5, end]  # every output time reached, then the end
    # At rest from the start: nothing is stepped and nothing called back.
    assert advance(flow, [1.0, 2.0], callback=lambda: seen.append(flow.elapsed_time)) == end
    assert seen == [0.25, 0.5, end] and flow.elapsed_time == end


def test_without_stop_criteria_the_run_goes_to_the_last_time():
    flow = pile_flow()
    times = [0.25 * k for k in range(1, 9)]
    seen = []
    end = advance(flow, times, callback=lambda: seen.append(flow.elapsed_time), stop=None)
    assert end == 2.0 and seen == times
    assert flow.at_rest and flow.came_to_rest < 1.0


def test_a_recorder_driven_to_its_stops_records_what_its_run_records():
    ran, driven = Recorder(slope_flow(), interval=0.1), Recorder(slope_flow(), interval=0.1)
    ran.run(0.35)
    stops = driven.stops(0.35)
    assert stops == [0.1, 0.2, 0.30000000000000004, 0.35]
    advance(driven.flow, stops, callback=driven.record_if_due)
    assert driven.times.tolist() == ran.times.tolist() == [0.0, 0.1, 0.2, 0.30000000000000004]
    for name in ("depth", "x_velocity"):
        expected = ran.to_dataset()[name].values
        assert driven.to_dataset()[name].values.tobytes() == expected.tobytes(), name


@pytest.mark.parametrize(
    "times, message",
    [
        ([0.2, 0.1], r"output times must increase \(got 0.1 s after 0.2 s\)"),
        ([0.1, 0.1], r"output times must increase \(got 0.1 s after 0.1 s\)"),
        ([0.1, -1.0], r"finite, non-negative numbers of seconds \(got -1.0\)"),
        ([0.1, math.nan], r"finite, non-negative numbers of seconds \(got nan\)"),
        ([math.inf], r"finite, non-negative numbers of seconds \(got inf\)"),
        ([0.25, 1.0], r"the first output time \(0.25 s\) is before the component's time \(0.5 s\)"),
    ],
)
def test_bad_output_times_are_refused_before_any_step(times, message):
    flow = slope_flow()
    flow.run_one_step(0.5)
    substeps = flow.substeps
    calls = []
    with pytest.raises(ValueError, match=message):
        advance(flow, times, callback=lambda: calls.append(flow.elapsed_time))
    assert flow.elapsed_time == 0.5 and flow.substeps == substeps and calls == []
