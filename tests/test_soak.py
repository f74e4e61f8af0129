"""Soak: the demo runs for ten minutes of simulated time; the deposit stays put, no volume lost.

Marked slow, not part of the default run: ``pytest -m slow tests/test_soak.py``.

The demo comes to rest after about 30 s. The deposit (thicker than the
runner's :data:`~landlab_granularflow.runner.DEPOSIT_DEPTH`) then never
moves again. The film left on the 32 degree slope (thinner than
``film_thickness``, about 3 m3 in all) keeps creeping down, and where it
gathers at the foot of the slope it grows a little thicker than the film
and slides at about 0.15 m/s from about 270 s on: the whole state is never
at rest (the expected failure below).
"""

import numpy as np
import pytest

from landlab_granularflow import runner
from landlab_granularflow.demo import DEMO_CONFIG

#: Simulated time, s, and the length of each call of run_one_step.
DURATION = 600.0
CALL = 10.0
#: Relative error allowed on the volume: round-off.
VOLUME_RTOL = 1e-12

pytestmark = pytest.mark.slow


def speed(grid):
    return np.hypot(grid.at_node["granular_flow__x_velocity"],
                    grid.at_node["granular_flow__y_velocity"])  # fmt: skip


@pytest.fixture(scope="module")
def soak():
    """What every call of a 600 s demo run did: time, balance, motion and change."""
    grid, flow, released = runner.build_run(runner.load_config(DEMO_CONFIG))
    depth = grid.at_node["granular_flow__depth"]
    calls = []
    while flow.elapsed_time < DURATION:
        before = depth.copy()
        flow.run_one_step(CALL)
        deposit = np.maximum(depth, before) > runner.DEPOSIT_DEPTH
        calls.append({
            "time": flow.elapsed_time,
            "sound": bool(np.all(np.isfinite(depth)) and np.all(depth >= 0.0)),
            "balance": (flow.total_volume + flow.volume_outflow - released) / released,
            "moving": not flow.at_rest,
            "deposit_speed": float(speed(grid)[deposit].max()),
            "deposit_changed": bool(np.any(depth[deposit] != before[deposit])),
            "changed": bool(np.any(depth != before)),
        })  # fmt: skip
    return calls


def stopped_at(calls):
    """Time of the first call after which no material thicker than the film moves."""
    return next(call["time"] for call in calls if not call["moving"])


def test_the_volume_is_kept_and_the_state_sound(soak):
    assert soak[-1]["time"] == DURATION
    for call in soak:
        assert call["sound"], call["time"]
        assert abs(call["balance"]) <= VOLUME_RTOL, call["time"]


def test_the_deposit_stays_at_rest(soak):
    stop = stopped_at(soak)
    assert stop < DURATION / 2
    for call in soak:
        if call["time"] > stop:
            assert call["deposit_speed"] == 0.0, call["time"]
            assert not call["deposit_changed"], call["time"]


@pytest.mark.xfail(
    strict=True, reason="the film drains off the slope and slides again where it gathers"
)
def test_nothing_moves_after_the_stop(soak):
    stop = stopped_at(soak)
    assert not any(call["moving"] for call in soak if call["time"] > stop)
    assert not soak[-1]["changed"]
