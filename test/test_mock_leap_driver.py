"""The mock LEAP hand across processes: first-order tracking, conventions, read-back services."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from sensor_msgs.msg import JointState

from afforddex_core.robots.leap_hand import LEAP_HAND, LEAP_OFFSET
from afforddex_msgs.srv import LeapEffort, LeapPosition, LeapPosVel, LeapPosVelEff, LeapVelocity
from afforddex_ros.conversions import time_to_s
from ros_fixtures import driver, wait_for

TAU = 0.05
STATES = "/leap_hand/joint_states"


@pytest.fixture
def hand(probe, launch):
    lp = launch([driver("mock_leap_driver", time_constant_s=TAU)], name="leap")
    probe.collect(JointState, STATES, 200)
    pubs = {t: probe.node.create_publisher(JointState, f"/{t}", 10) for t in ("cmd_leap", "cmd_allegro", "cmd_ones")}
    wait_for(lambda: probe.messages(STATES) and all(p.get_subscription_count() for p in pubs.values()), 30,
             "the mock LEAP hand")
    return probe, pubs, lp


def latest(probe) -> np.ndarray:
    msgs = wait_for(lambda: probe.messages(STATES), 5, "a hand state")
    return np.asarray(msgs[-1].position)


def settle(probe, target, tol=1e-6, timeout=5.0):
    wait_for(lambda: np.max(np.abs(latest(probe) - target)) < tol, timeout, "the hand to settle")


def test_cmd_leap_step_within_1e3_after_five_time_constants(hand):
    probe, pubs, _ = hand
    step = np.full(16, 0.1)  # model radians; the command is in the LEAP convention (pi = flat)
    probe.clear(STATES)
    sent = probe.now_s()
    pubs["cmd_leap"].publish(JointState(position=list(step + LEAP_OFFSET)))
    def after_five_tau():
        # the driver starts on the command at its first tick after the command arrives; a stalled delivery
        # (states still at rest after `sent`) moves the start to the last state at rest
        msgs = probe.messages(STATES)
        at_rest = [time_to_s(m.header.stamp) for m in msgs if np.max(np.abs(np.asarray(m.position))) < 1e-12]
        start = max([sent, *at_rest])
        return [np.asarray(m.position) for m in msgs if time_to_s(m.header.stamp) - start >= 5 * TAU]

    at5 = wait_for(after_five_tau, 5, "a state stamped five time constants after the command")
    err = float(np.max(np.abs(at5[0] - step)))
    assert err <= 1e-3, f"error {err:.2e} rad after 5 tau"


def test_large_step_follows_the_first_order_law(hand):
    probe, pubs, _ = hand
    step = np.array([0.5, 1.5, 1.2, 1.0] * 3 + [1.5, 1.0, 0.8, 0.8])
    probe.clear(STATES)
    pubs["cmd_leap"].publish(JointState(position=list(step + LEAP_OFFSET)))
    settle(probe, step, tol=1e-4)
    msgs = [m for m in probe.messages(STATES) if np.max(np.abs(np.asarray(m.position) - step)) > 1e-4]
    # states published before the command arrived sit still: start at the last of them (the driver steps the
    # whole tick toward a target that arrives mid-tick, so that pair obeys the law too)
    rest = np.asarray(msgs[0].position)
    moved = [i for i, m in enumerate(msgs) if np.max(np.abs(np.asarray(m.position) - rest)) > 1e-9]
    assert moved, "the hand never moved"
    msgs = msgs[max(moved[0] - 1, 0):]
    assert len(msgs) >= 10, "too few states while moving"
    ratios = []
    for a, b in zip(msgs, msgs[1:], strict=False):
        dt = time_to_s(b.header.stamp) - time_to_s(a.header.stamp)
        ea, eb = step - np.asarray(a.position), step - np.asarray(b.position)
        if np.all(np.abs(ea) > 1e-3):
            ratios.append(np.max(np.abs(eb / ea - math.exp(-dt / TAU))))
    # each tick shrinks the error by exp(-dt / tau), the exact first-order solution
    assert ratios and max(ratios) < 5e-5, max(ratios)  # stamps are float seconds since 1970: ~0.2 us


def test_read_back_services_use_the_leap_convention(hand):
    probe, pubs, _ = hand
    target = np.linspace(0.0, 0.6, 16)
    pubs["cmd_leap"].publish(JointState(position=list(target + LEAP_OFFSET)))
    settle(probe, target)
    pos = np.asarray(probe.call(LeapPosition, "/leap_position", LeapPosition.Request()).position)
    assert pos.shape == (16,) and np.allclose(pos, target + math.pi, atol=1e-5)
    vel = np.asarray(probe.call(LeapVelocity, "/leap_velocity", LeapVelocity.Request()).velocity)
    assert vel.shape == (16,) and np.max(np.abs(vel)) < 1e-3
    eff = np.asarray(probe.call(LeapEffort, "/leap_effort", LeapEffort.Request()).effort)
    assert eff.shape == (16,)
    pv = probe.call(LeapPosVel, "/leap_pos_vel", LeapPosVel.Request())
    assert np.allclose(pv.position, pos, atol=1e-5) and len(pv.velocity) == 16
    pve = probe.call(LeapPosVelEff, "/leap_pos_vel_eff", LeapPosVelEff.Request())
    assert len(pve.position) == len(pve.velocity) == len(pve.effort) == 16


def test_commands_are_clamped_to_the_joint_limits(hand):
    probe, pubs, lp = hand
    pubs["cmd_leap"].publish(JointState(position=[10.0] * 16))  # far beyond every upper limit
    settle(probe, LEAP_HAND.upper, tol=1e-5)
    assert "clamped" in lp.output()


def test_nan_entries_are_ignored_with_a_warning(hand):
    probe, pubs, lp = hand
    base = np.full(16, 0.2)
    pubs["cmd_leap"].publish(JointState(position=list(base + LEAP_OFFSET)))
    settle(probe, base)
    cmd = base + 0.1
    cmd[[3, 7]] = math.nan
    pubs["cmd_leap"].publish(JointState(position=list(cmd + LEAP_OFFSET)))
    expected = np.where(np.isnan(cmd), base, cmd)
    settle(probe, expected)
    assert all(np.all(np.isfinite(m.position)) for m in probe.messages(STATES))
    assert "NaN/inf" in lp.output()


def test_wrong_length_and_wrong_names_are_refused(hand):
    probe, pubs, lp = hand
    before = latest(probe)
    pubs["cmd_leap"].publish(JointState(position=[3.5] * 5))
    pubs["cmd_leap"].publish(JointState(name=[f"j{i}" for i in range(16)], position=[3.5] * 16))
    wait_for(lambda: "expected 16 positions" in lp.output() and "are not this hand's" in lp.output(), 5, "errors")
    time.sleep(0.1)
    assert np.array_equal(latest(probe), before)


def test_named_commands_are_reordered_by_name(hand):
    probe, pubs, _ = hand
    target = np.linspace(0.05, 0.8, 16)
    names = list(LEAP_HAND.names)[::-1]
    pubs["cmd_leap"].publish(JointState(name=names, position=list((target + LEAP_OFFSET)[::-1])))
    settle(probe, target)
    assert list(probe.messages(STATES)[-1].name) == list(LEAP_HAND.names)


def test_allegro_and_ones_commands(hand):
    probe, pubs, _ = hand
    target = np.full(16, 0.3)
    pubs["cmd_allegro"].publish(JointState(position=list(target)))
    settle(probe, target)
    pubs["cmd_ones"].publish(JointState(position=[-1.0] * 16))
    settle(probe, LEAP_HAND.lower)
