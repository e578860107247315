"""Core trajectory model: validation reasons and interpolation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from afforddex_core.control.trajectory import JointTrajectory, TrajectoryPoint, TrajectoryRejected, plan_trajectory
from afforddex_core.robots.gen3 import GEN3_6DOF, GEN3_HOME

NAMES = GEN3_6DOF.names
HOME = np.array(GEN3_HOME)


def plan(points, names=NAMES, start=HOME):
    return plan_trajectory(JointTrajectory(names, points), GEN3_6DOF, start)


def test_linear_segments_pass_through_every_waypoint():
    p = plan([TrajectoryPoint(1.0, HOME + 0.1), TrajectoryPoint(2.0, HOME + 0.3)])
    assert p.kinds == ["linear", "linear"]
    assert np.allclose(p.sample(0.5)[0], HOME + 0.05) and np.allclose(p.sample(1.0)[0], HOME + 0.1)
    assert np.allclose(p.sample(1.5)[1], 0.2) and np.allclose(p.sample(9.0)[0], HOME + 0.3)
    assert np.allclose(p.sample(9.0)[1], 0.0)


def test_cubic_and_quintic_segments_match_their_boundary_conditions():
    v = np.full(6, 0.2)
    a = np.full(6, -0.1)
    for point, kind in ((TrajectoryPoint(1.0, HOME + 0.1, v), "cubic"), (TrajectoryPoint(1.0, HOME + 0.1, v, a), "quintic")):
        p = plan([point, TrajectoryPoint(2.0, HOME + 0.3, np.zeros(6), np.zeros(6))])
        assert p.kinds[0] == kind
        q, qd = p.sample(1.0 - 1e-9)
        assert np.allclose(q, HOME + 0.1, atol=1e-6) and np.allclose(qd, v, atol=1e-5)
        assert np.allclose(p.sample(2.0 - 1e-9)[0], HOME + 0.3, atol=1e-6)
        # numerical derivative agrees with the reported velocity
        t, h = 0.37, 1e-6
        assert np.allclose((p.sample(t + h)[0] - p.sample(t - h)[0]) / (2 * h), p.sample(t)[1], atol=1e-5)


def test_joint_order_of_the_message_is_mapped_by_name():
    names = list(reversed(NAMES))
    target = HOME + np.arange(6) * 0.05
    p = plan([TrajectoryPoint(2.0, list(reversed(target)))], names=names)
    assert np.allclose(p.final_positions, target)


def test_a_point_at_time_zero_equal_to_the_start_is_accepted():
    p = plan([TrajectoryPoint(0.0, HOME), TrajectoryPoint(1.0, HOME + 0.1)])
    assert p.duration == 1.0


@pytest.mark.parametrize(
    "points, names, reason",
    [
        ([TrajectoryPoint(1.0, HOME)], [], "no joint names"),
        ([TrajectoryPoint(1.0, HOME)], list(NAMES[:5]) + ["joint_1"], "duplicate"),
        ([TrajectoryPoint(1.0, [0.0] * 5)], NAMES, "5 values for 6 joints"),
        ([TrajectoryPoint(-1.0, HOME)], NAMES, "negative"),
        ([TrajectoryPoint(math.inf, HOME)], NAMES, "not finite"),
        ([TrajectoryPoint(1.0, [])], NAMES, "positions are empty"),
        ([TrajectoryPoint(1.0, HOME + 0.1, [], [0.1] * 3)], NAMES, "accelerations has 3 values"),
        ([TrajectoryPoint(1.0, np.r_[HOME[:4], 2.5, HOME[5]])], NAMES, "joint_5 = 2.5000 rad is outside"),
        ([TrajectoryPoint(1.0, np.r_[7.0, HOME[1:]])], NAMES, "joint_1 = 7.0000 rad is outside"),
    ],
)
def test_rejection_reasons(points, names, reason):
    with pytest.raises(TrajectoryRejected, match=reason):
        plan(points, names=names)


def test_a_cubic_overshoot_past_the_velocity_limit_is_caught():
    # endpoints within limits, but the given end velocities make the spline overshoot its speed
    v = np.r_[1.3, 0, 0, 0, 0, 0]
    with pytest.raises(TrajectoryRejected, match="joint_1 needs"):
        plan([TrajectoryPoint(1.0, HOME + np.r_[1.2, 0, 0, 0, 0, 0], v)])


def test_continuous_joints_use_the_two_pi_cap():
    p = plan([TrajectoryPoint(10.0, np.r_[6.0, HOME[1:]])])
    assert p.final_positions[0] == 6.0


def test_a_cubic_that_overshoots_a_position_limit_between_points_is_caught():
    # both points lie inside joint_2's range, but the spline through them at speed swings past 2.24 rad
    near = np.r_[HOME[0], 2.2, HOME[2:]]
    v = np.r_[0, 0.8, 0, 0, 0, 0]
    with pytest.raises(TrajectoryRejected, match="segment 1: the interpolated path takes joint_2 outside"):
        plan([TrajectoryPoint(4.0, near, v), TrajectoryPoint(8.0, near, np.zeros(6))])
    plan([TrajectoryPoint(4.0, near, np.zeros(6)), TrajectoryPoint(8.0, near, np.zeros(6))])  # at rest: inside
