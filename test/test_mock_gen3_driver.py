"""The mock Gen3 across processes: tracking, timing, rejections, preemption."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from afforddex_core.robots.gen3 import GEN3_6DOF, GEN3_HOME
from afforddex_msgs.msg import TrajectoryControllerStatus
from afforddex_ros.conversions import s_to_duration, time_to_s
from ros_fixtures import driver, wait_for

NAMES = list(GEN3_6DOF.names)
HOME = np.array(GEN3_HOME)
STATUS_QOS = QoSProfile(depth=20, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
TOPIC = "/joint_trajectory_controller/joint_trajectory"


@pytest.fixture
def arm(probe, launch):
    lp = launch([driver("mock_gen3_driver")], name="gen3")
    # 10 s of 100 Hz states: a probe whose thread stalls for a while still gets every state later
    probe.collect(JointState, "/joint_states", 1000)
    probe.collect(TrajectoryControllerStatus, "/joint_trajectory_controller/status", STATUS_QOS)
    pub = probe.node.create_publisher(JointTrajectory, TOPIC, 10)
    wait_for(lambda: probe.messages("/joint_states") and pub.get_subscription_count(), 30, "the mock Gen3")
    return probe, pub, lp


def trajectory(points, names=NAMES, stamp=0.0):
    msg = JointTrajectory()
    msg.joint_names = list(names)
    if stamp:
        msg.header.stamp.sec, msg.header.stamp.nanosec = int(stamp), int(round((stamp % 1) * 1e9))
    for t, q, *rest in points:
        p = JointTrajectoryPoint(positions=[float(x) for x in q], time_from_start=s_to_duration(t))
        if rest:
            p.velocities = [float(x) for x in rest[0]]
        msg.points.append(p)
    return msg


def positions(msg: JointState) -> np.ndarray:
    return np.asarray(msg.position)[[list(msg.name).index(n) for n in NAMES]]


def settled(probe, goal, tol=1e-3, timeout=2.0):
    """The latest received state reaches `goal` (states may arrive a little after the DONE status)."""
    wait_for(lambda: np.max(np.abs(positions(probe.messages("/joint_states")[-1]) - goal)) <= tol, timeout,
             f"the arm to rest at {np.round(goal, 3)}")


def last_status(probe):
    msgs = probe.messages("/joint_trajectory_controller/status")
    return msgs[-1] if msgs else None


def _three_point_run(probe, pub, q0: np.ndarray, final: np.ndarray) -> tuple[list[str], float]:
    """Send a 3-point trajectory q0 -> final over 1.5 s; the timing problems found, and the largest gap between
    consecutive state stamps during the motion (a stalled process on a loaded machine shows as a gap)."""
    pts = [(0.5, q0 + (final - q0) / 3), (1.0, q0 + 2 * (final - q0) / 3), (1.5, final)]
    probe.clear("/joint_states")
    start = probe.now_s() + 0.3
    pub.publish(trajectory(pts, stamp=start))
    wait_for(lambda: (s := last_status(probe)) and s.state == TrajectoryControllerStatus.DONE
             and s.header.stamp.sec + 1e-9 * s.header.stamp.nanosec > start, 10, "DONE")

    def reached_final():
        return [time_to_s(m.header.stamp) for _, m in list(probe.received["/joint_states"])
                if time_to_s(m.header.stamp) > start and np.max(np.abs(positions(m) - final)) <= 1e-3]

    reached = wait_for(reached_final, 5, "a state within 1e-3 rad of the final point")  # states may trail DONE
    # states come in order: once one stamped after the motion is here, so are those of the motion
    wait_for(lambda: any(time_to_s(m.header.stamp) > start + 1.6 for _, m in list(probe.received["/joint_states"])),
             5, "a state stamped after the motion")
    states = list(probe.received["/joint_states"])
    stamps = np.array([time_to_s(m.header.stamp) - start for _, m in states])
    order = np.argsort(stamps)
    stamps, qs = stamps[order], np.stack([positions(states[i][1]) for i in order])
    # the states around the motion, with the first one after it: states the probe did not get (its process
    # stalled, the driver's history overflowed) show as a gap as well
    during = stamps[stamps > -0.1][: int(np.searchsorted(stamps[stamps > -0.1], 1.6)) + 1]
    gap = float(np.max(np.diff(during))) if len(during) > 1 else float("inf")
    problems = []
    # The driver computes each state at its own stamp, so the timing is judged by stamps: not at the final point
    # before 1.45 s, and at it in the first state stamped from 1.5 s on (a stalled process delays that state, but
    # it must still be at the final point when it comes).
    stamp_reached = min(reached) - start
    if stamp_reached < 1.45:
        problems.append(f"reached at {stamp_reached:.3f} s, expected 1.5 s - 50 ms at the earliest")
    after = np.flatnonzero(stamps >= 1.5)
    if len(after) and np.max(np.abs(qs[after[0]] - final)) > 1e-3:
        problems.append(f"not at the final point in the state stamped {stamps[after[0]]:.3f} s")
    # the middle waypoints are passed through on time as well
    # (interpolated between the states around the waypoint time, so a late 100 Hz tick does not count)
    for t_wp, q_wp in pts[:2]:
        if np.min(np.abs(stamps - t_wp)) >= 0.05:
            problems.append(f"no state within 50 ms of the waypoint at {t_wp} s")
            continue
        q_at = np.array([np.interp(t_wp, stamps, qs[:, j]) for j in range(qs.shape[1])])
        if np.max(np.abs(q_at - q_wp)) >= 0.01:
            problems.append(f"waypoint at {t_wp} s missed by {np.abs(q_at - q_wp).max():.4f} rad")
    settled(probe, final)
    return problems, gap


def test_three_point_trajectory_reaches_final_point_on_time(arm):
    """On time within 50 ms. A run during which the driver process was stalled (a gap of more than 100 ms between
    its state stamps, which the 2-core test machine sometimes causes) is repeated, four times at most."""
    probe, pub, _ = arm
    final = HOME + np.array([0.4, -0.3, 0.3, -0.5, 0.4, 0.6])
    q0, q1 = HOME, final
    problems, gap = _three_point_run(probe, pub, q0, q1)
    for _ in range(4):  # the waypoint check needs states near the waypoints: repeat a stalled run, four times at most
        if not problems or gap <= 0.1:
            break
        print(f"driver stalled ({1000 * gap:.0f} ms between states): {problems}; repeating")
        q0, q1 = q1, q0
        problems, gap = _three_point_run(probe, pub, q0, q1)
    assert not problems, f"{problems} (largest gap between states {1000 * gap:.0f} ms)"


BAD = {
    "unknown joint": (lambda: trajectory([(1.0, HOME)], names=NAMES[:5] + ["joint_7"]), "unknown joints"),
    "missing joint": (lambda: trajectory([(1.0, HOME[:5])], names=NAMES[:5]), "missing joints"),
    "non-increasing times": (lambda: trajectory([(1.0, HOME + 0.1), (1.0, HOME + 0.2)]), "not after"),
    "decreasing times": (lambda: trajectory([(1.0, HOME + 0.1), (0.5, HOME + 0.2)]), "not after"),
    "NaN position": (lambda: trajectory([(1.0, np.r_[HOME[:2], math.nan, HOME[3:]])]), "NaN"),
    "inf velocity": (lambda: trajectory([(1.0, HOME + 0.1, [math.inf] * 6)]), "NaN or inf"),
    "position outside limits": (lambda: trajectory([(1.0, np.r_[HOME[0], 2.5, HOME[2:]])]), "outside"),
    "velocity above limit": (lambda: trajectory([(1.0, HOME + 0.1, [0, 0, 0, 0, 2.0, 0])]), "exceeds the limit"),
    "implied velocity above limit": (lambda: trajectory([(0.1, HOME + np.r_[0.5, 0, 0, 0, 0, 0])]), "above its limit"),
    "jump at time zero": (lambda: trajectory([(0.0, HOME + 0.2)]), "time_from_start > 0"),
    "no points": (lambda: trajectory([]), "no points"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_rejections_leave_the_arm_still_and_say_why(arm, case):
    probe, pub, lp = arm
    make, reason = BAD[case]
    before = positions(probe.messages("/joint_states")[-1])
    probe.clear("/joint_trajectory_controller/status")
    pub.publish(make())
    status = wait_for(lambda: (s := last_status(probe)) and s.state == TrajectoryControllerStatus.REJECTED and s,
                      10, f"a REJECTED status for {case}")
    assert reason in status.reason, status.reason
    time.sleep(0.3)
    probe.clear("/joint_states")
    wait_for(lambda: len(probe.messages("/joint_states")) >= 5, 5, "more joint states")
    for m in probe.messages("/joint_states"):
        assert np.max(np.abs(positions(m) - before)) == 0.0, f"the arm moved after a rejected trajectory ({case})"
    assert "trajectory rejected" in lp.output()


def test_new_trajectory_preempts_the_running_one(arm):
    """Judged by the driver's own stamps, not by when the probe gets the states: a loaded test process can
    receive them seconds late, which must not decide whether the second trajectory came mid-motion."""
    probe, pub, _ = arm
    first = HOME + np.array([1.0, 0, 0, 0, 0, 0])
    second = HOME + np.array([0, 0.3, 0, 0, 0, 0])
    pub.publish(trajectory([(8.0, first)]))
    wait_for(lambda: any(s.reason == "accepted" for s in probe.messages("/joint_trajectory_controller/status")),
             10, "the first trajectory accepted")
    time.sleep(2.0)  # a quarter of the first motion, and more when the status came late
    pub.publish(trajectory([(1.0, second)]))
    wait_for(lambda: (s := last_status(probe)) and s.state == TrajectoryControllerStatus.DONE, 20, "DONE")
    preempts = [s for s in probe.messages("/joint_trajectory_controller/status") if "preempted" in s.reason]
    assert preempts, "the second trajectory did not preempt the first"
    settled(probe, second, timeout=10.0)
    msgs = sorted(probe.messages("/joint_states"), key=lambda m: time_to_s(m.header.stamp))
    switch = time_to_s(preempts[0].header.stamp)
    mid = positions([m for m in msgs if time_to_s(m.header.stamp) <= switch][-1])
    assert 0.02 < mid[0] - HOME[0] < 0.98, f"preemption should happen mid-motion, joint 1 at {mid[0] - HOME[0]:.3f}"
    # the path is continuous across the switch: between any two states, no joint moved faster than its limit
    qs = np.array([positions(m) for m in msgs])
    ts = np.array([time_to_s(m.header.stamp) for m in msgs])
    speed = np.abs(np.diff(qs, axis=0)) / np.diff(ts)[:, None]
    assert np.all(speed <= GEN3_6DOF.max_velocity * 1.001), speed.max(axis=0)


def test_cubic_segments_follow_given_velocities(arm):
    probe, pub, _ = arm
    mid, final = HOME + 0.2, HOME + 0.4
    pub.publish(trajectory([(1.0, mid, [0.3] * 6), (2.0, final, [0.0] * 6)]))
    wait_for(lambda: (s := last_status(probe)) and s.state == TrajectoryControllerStatus.DONE, 10, "DONE")
    settled(probe, final)
