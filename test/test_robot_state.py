"""LatestRobotState: the grasp_generation node's measured start for its execution check."""

from __future__ import annotations

import time
from types import SimpleNamespace

import numpy as np

from afforddex_ros.robot_state import LatestRobotState


def _state(names, values):
    return SimpleNamespace(name=list(names), position=list(values))


def test_both_recent_states_give_the_joints_in_the_asked_order():
    latest = LatestRobotState(["a1", "a2"], ["h1"], max_age_s=5.0)
    assert latest.get() is None  # nothing heard yet
    latest.on_arm(_state(["a2", "x", "a1"], [2.0, 9.0, 1.0]))
    assert latest.get() is None  # the hand has not spoken
    latest.on_hand(_state(["h1"], [0.5]))
    arm, hand = latest.get()
    assert np.array_equal(arm, [1.0, 2.0]) and np.array_equal(hand, [0.5])


def test_a_stale_incomplete_or_non_finite_state_is_not_used():
    latest = LatestRobotState(["a1"], ["h1"], max_age_s=0.05)
    latest.on_arm(_state(["a1"], [1.0]))
    latest.on_hand(_state(["h1"], [0.5]))
    assert latest.get() is not None
    time.sleep(0.1)
    assert latest.get() is None  # older than max_age_s
    latest.on_arm(_state(["a1"], [float("nan")]))
    latest.on_hand(_state(["h1"], [0.5]))
    assert latest.get() is None
    latest.on_arm(_state(["other"], [1.0]))
    assert latest.get() is None
