"""Core models behind the mock hand and the fault injection; LEAP conventions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from afforddex_core.control.faults import FaultClock, FaultConfig
from afforddex_core.control.first_order import FirstOrderJoints
from afforddex_core.robots.leap_hand import LEAP_HAND, driver_to_model, model_to_driver, ones_to_model


def test_first_order_step_is_exact_for_any_step_size():
    hand = FirstOrderJoints(LEAP_HAND, 0.05)
    hand.set_target(np.full(16, 1.0))
    for _ in range(25):
        hand.step(0.01)
    assert np.allclose(hand.positions, 1.0 - math.exp(-5.0))
    one = FirstOrderJoints(LEAP_HAND, 0.05)
    one.set_target(np.full(16, 1.0))
    one.step(0.25)
    assert np.allclose(one.positions, hand.positions)


def test_first_order_keeps_old_targets_for_nan_and_clamps():
    hand = FirstOrderJoints(LEAP_HAND, 0.05)
    target = np.full(16, 0.5)
    target[0] = math.nan
    target[1] = 99.0
    clamped = hand.set_target(target)
    assert clamped == ["if_mcp"] and hand.target[0] == 0.0 and hand.target[1] == LEAP_HAND.upper[1]
    with pytest.raises(ValueError):
        hand.set_target(np.zeros(3))
    with pytest.raises(ValueError):
        FirstOrderJoints(LEAP_HAND, 0.0)


def test_leap_conventions_round_trip():
    q = np.linspace(-0.3, 1.0, 16)
    assert np.allclose(driver_to_model(model_to_driver(q)), q)
    assert np.allclose(model_to_driver(np.zeros(16)), math.pi)  # pi = flat on the real hand
    assert np.allclose(ones_to_model(np.full(16, -1.0)), LEAP_HAND.lower)
    assert np.allclose(ones_to_model(np.full(16, 1.0)), LEAP_HAND.upper)
    assert LEAP_HAND.names[:4] == ("if_abd", "if_mcp", "if_pip", "if_dip") and LEAP_HAND.names[12] == "th_cmc"


def test_fault_clock():
    clock = FaultClock(FaultConfig(silence_after_s=1.0, freeze_after_s=-1.0, noise_std=0.0))
    assert not clock.silenced(0.5) and clock.silenced(1.0) and not clock.frozen(100.0)
    assert np.array_equal(clock.noisy(np.ones(3)), np.ones(3))
    with pytest.raises(ValueError):
        FaultConfig(noise_std=-1.0)
    with pytest.raises(ValueError):
        FaultConfig(crash_after_s=math.nan)
