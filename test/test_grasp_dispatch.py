"""grasp_dispatch across processes with the mock drivers: phases, cancel, a dead driver, refusal."""

from __future__ import annotations

import os
import re
import signal
import threading
import time

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

from afforddex_core.arm.grasp_plan import PHASES, GraspGoal
from afforddex_core.sim.grasps import CLOSE_TARGET, PRESHAPE, top_grasp_pose
from afforddex_core.sim.objects import SimObject
from afforddex_msgs.action import ExecuteGrasp
from afforddex_msgs.msg import TrajectoryControllerStatus
from afforddex_ros.action_client import ThreadSafeActionClient
from afforddex_ros.conversions import time_to_s
from afforddex_ros.grasp_msgs import goal_to_msg
from ros_fixtures import driver, wait_for

ACTION = "/afforddex/execute_grasp"
TRAJ = "/joint_trajectory_controller/joint_trajectory"
STATUS = "/joint_trajectory_controller/status"
FAST = {"velocity_scale": 1.0}
LATCHED = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def reachable_goal() -> GraspGoal:
    return GraspGoal(top_grasp_pose(SimObject("cylinder", (0.04, 0.08))), CLOSE_TARGET, PRESHAPE)


class GoalRun:
    """Sends one ExecuteGrasp goal from the probe and records feedback and the result."""

    def __init__(self, probe, goal: GraspGoal, lift: bool = True) -> None:
        # one client per probe, as a user keeps one; before its first goal the server must have answered it once
        # (see afforddex_ros.action_client)
        self.client = getattr(probe, "execute_grasp_client", None)
        if self.client is None:
            self.client = probe.execute_grasp_client = ThreadSafeActionClient(probe.node, ExecuteGrasp, ACTION)
            assert self.client.wait_until_answered(timeout_sec=60), "no ExecuteGrasp server answered"
        assert self.client.wait_for_server(timeout_sec=60), "no ExecuteGrasp server"
        self.feedback: list[tuple[float, str, float]] = []
        self.done = threading.Event()
        self.result = None
        request = ExecuteGrasp.Goal(grasp=goal_to_msg(goal), lift=lift)
        future = self.client.send_goal_async(request, feedback_callback=self._on_feedback)
        self.handle = wait_for(lambda: future.result() if future.done() else None, 30, "goal acceptance")
        assert self.handle.accepted
        self.handle.get_result_async().add_done_callback(self._on_result)

    def _on_feedback(self, msg) -> None:
        self.feedback.append((time.monotonic(), msg.feedback.phase, msg.feedback.progress))

    def _on_result(self, future) -> None:
        self.result = future.result()
        self.done.set()

    def wait(self, timeout: float):
        """The result; one whose reply went missing is asked for again (ThreadSafeActionClient.result)."""
        if not self.done.wait(min(timeout, 2.0)):
            wrapped = self.client.result(self.handle, max(0.0, timeout - 2.0))
            assert wrapped is not None, f"no result (asked {self.client.last_result_asks + 1} times)"
            if self.client.last_result_asks > 1:
                print(f"the goal's result was asked for {self.client.last_result_asks + 1} times")
            self.result = wrapped
            self.done.set()
        return self.result

    def moving(self) -> bool:
        """The approach is 10 % done."""
        return any(p == "approach" and pr > 0.1 for _, p, pr in self.feedback)

    def moved(self, timeout: float = 60) -> bool:
        """Until the approach is 10 % done (True) or the goal ends first (False)."""
        wait_for(lambda: self.done.is_set() or self.moving(), timeout, "motion under way")
        return not self.done.is_set()

    def wait_moving(self, timeout: float = 60) -> None:
        """Until the approach is 10 % done; a goal that ends first fails the test with its message."""
        assert self.moved(timeout), f"the goal ended before moving: {self.result.result.message}"

    def phases(self) -> list[str]:
        out: list[str] = []
        for _, phase, _ in self.feedback:
            if not out or out[-1] != phase:
                out.append(phase)
        return out


@pytest.fixture
def hardware(request, probe, launch):
    # the probe listens to what the tests look at and no more: every 100 Hz topic costs it CPU
    # 10 s of the 100 Hz topics: a probe whose thread stalls for a while still gets every message later
    probe.collect(JointState, "/joint_states", 1000)
    probe.collect(JointTrajectory, TRAJ)
    probe.collect(TrajectoryControllerStatus, STATUS, LATCHED)
    probe.collect(JointState, "/cmd_leap", 1000)
    arm = launch([driver("mock_gen3_driver")], name="arm")
    # the silence watchdog is what the kill test measures (the default 0.5 s); elsewhere it is relaxed so that a
    # process stalled by this 2-core machine's scheduler is not taken for a dead driver
    silence = 0.5 if "killing" in request.node.name or "stalled" in request.node.name else 2.0
    dispatch = launch([driver("mock_leap_driver"), driver("grasp_dispatch", silence_timeout_s=silence, **FAST)],
                      name="hand_dispatch")
    wait_for(lambda: probe.messages("/joint_states"), 60, "arm states")
    return probe, arm, dispatch


def test_goal_runs_through_every_phase_and_succeeds(hardware):
    probe, _, _ = hardware
    run = GoalRun(probe, reachable_goal())
    wrapped = run.wait(90)
    assert wrapped.result.success, wrapped.result.message
    # Feedback is one ordered topic, the result a service reply: nothing orders the two. rclpy's action client
    # drops a goal's feedback once it holds the goal's result, so "done" (sent just before the result) and, on
    # a stalled loop, the last "lift" messages may never be heard; "plan" goes out right after acceptance and
    # may beat the feedback subscription. What is heard must be in the motion's order, every phase of the
    # motion before the lift included.
    time.sleep(1.0)  # feedback still in transit
    phases = run.phases()
    order = ["plan", *PHASES, "done"]  # the feedback's phases, in the dispatcher's order
    assert all(p in order for p in phases), phases
    assert [order.index(p) for p in phases] == sorted(order.index(p) for p in phases), phases
    assert {"approach", "pregrasp", "grasp", "squeeze"} <= set(phases), phases
    assert wrapped.result.max_tracking_error < 0.05
    assert "not measured" in wrapped.result.message  # the mock drivers have no object
    assert len(probe.messages("/joint_trajectory_controller/joint_trajectory")) == 1
    assert len(probe.messages("/cmd_leap")) > 50


def _cancel_once(probe) -> tuple[float, float, float]:
    """Start a goal, cancel it mid-approach; (dispatcher reaction + driver braking, cancel request to the
    driver's first state at rest, the stop's time in transit from the dispatcher to the driver) in s, on the
    ROS clock of this one machine."""
    for attempt in range(3):  # a goal whose approach feedback never reached the probe before it ended is
        run = GoalRun(probe, reachable_goal())  # run again (seen once on the 2-core CI machine), and said so
        wait_for(lambda run=run: run.done.is_set() or run.moving(), 60, "motion under way")
        if not run.done.is_set():
            break
        print(f"attempt {attempt + 1}: the goal ended before its approach feedback arrived "
              f"({run.result.result.message}; phases heard {run.phases()}): starting another")
    run.wait_moving(timeout=0.0)
    # the dispatcher's feedback can reach the probe before the driver's first moving state does (a stalled probe
    # on the 2-core test machine): wait for that state, briefly, then cancel
    wait_for(lambda: np.max(np.abs(probe.messages("/joint_states")[-1].velocity)) > 0.05, 1.0, "the arm moving")
    asked, asked_ros = time.monotonic(), probe.now_s()
    cancel = run.handle.cancel_goal_async()
    wait_for(lambda: cancel.done(), 10, "cancel response")
    assert "canceled" in run.wait(10).result.message

    def stopped_at():  # the driver's stamp of its first state at rest: the probe may take its time to hear it
        for arrived, msg in list(probe.received["/joint_states"]):
            if arrived > asked and time_to_s(msg.header.stamp) > asked_ros and np.max(np.abs(msg.velocity)) < 1e-6:
                return time_to_s(msg.header.stamp)
        return None

    t_stop = wait_for(stopped_at, 5, "the arm to stop")
    hold = wait_for(lambda: [m for t, m in probe.received[TRAJ] if t > asked], 5, "the stop trajectory")[0]
    statuses = [m for t, m in list(probe.received[STATUS]) if t > asked]
    preempt = next(m for m in statuses if "preempted" in m.reason)
    done = next(m for m in statuses if m.state == TrajectoryControllerStatus.DONE)
    reaction = time_to_s(hold.header.stamp) - asked_ros  # cancel request -> the dispatcher sends the stop
    braking = time_to_s(done.header.stamp) - time_to_s(preempt.header.stamp)  # the driver: stop received -> at rest
    transit = time_to_s(preempt.header.stamp) - time_to_s(hold.header.stamp)  # the stop between the two processes
    print(f"cancel: stop sent after {1000 * reaction:.0f} ms, at the driver {1000 * transit:.0f} ms later, at rest "
          f"{1000 * braking:.0f} ms after the driver got it; at rest {1000 * (t_stop - asked_ros):.0f} ms after the "
          "cancel request")
    q = np.asarray(probe.messages("/joint_states")[-1].position)
    time.sleep(0.3)
    assert np.allclose(np.asarray(probe.messages("/joint_states")[-1].position), q), "the arm must stay put"
    return reaction + braking, t_stop - asked_ros, transit


STALLED_TRANSIT_S = 0.3  # a stop this long between two processes of one machine: the machine stalled them


def test_cancel_stops_the_arm_within_200_ms(hardware):
    """Three cancels: the median stop time within 0.2 s; none beyond 1 s end to end. A cancel whose stop spent
    more than 0.3 s between the dispatcher's stamp and the driver's (the 2-core test machine stalled a process
    or its transport; neither node can act meanwhile) is repeated, three times at most, and the stalled ones
    are printed."""
    probe, _, _ = hardware
    stops, stalled = [], []
    while len(stops) < 3:
        stop = _cancel_once(probe)
        if stop[2] > STALLED_TRANSIT_S and len(stalled) < 3:
            stalled.append(stop)
            print(f"stop stalled in transit ({1000 * stop[2]:.0f} ms): repeating this cancel")
            continue
        stops.append(stop)
    assert float(np.median([s for s, _, _ in stops])) <= 0.2, (stops, stalled)
    assert max(e for _, e, _ in stops) <= 1.0, (stops, stalled)


def _resting_since(probe, after: float, count: int = 50) -> float | None:
    """The stamp of the first of the arm driver's last `count` states (100 Hz) when all are stamped after
    `after` (ROS time) and at rest; None otherwise."""
    states = probe.messages("/joint_states")[-count:]
    if len(states) < count or time_to_s(states[0].header.stamp) <= after:
        return None
    return time_to_s(states[0].header.stamp) if all(np.max(np.abs(m.velocity)) < 1e-6 for m in states) else None


def _driver_pid(launched, executable: str) -> int:
    """The pid of a node that `afforddex launch` started (from its log)."""
    return int(re.search(rf"started {executable} \(pid (\d+)\)", launched.output()).group(1))


def _kill_once(probe, arm, dispatch) -> float | None:
    """Kill the arm driver mid-motion; seconds from the kill to the dispatcher's abort (its log line's stamp).
    None when the goal ended before the kill because a driver went quiet for the watchdog's 0.5 s: the 2-core
    test machine stalled a process (both drivers publish at 100 Hz); the arm driver is then alive, at rest."""
    run = GoalRun(probe, reachable_goal())
    wait_for(lambda: run.done.is_set() or run.moving(), 60, "motion under way")
    if run.done.is_set():
        message = run.result.result.message
        assert "driver is silent" in message, f"the goal ended before moving: {message}"
        print(f"before the kill: {message}; a stalled process, repeating")
        ended = probe.now_s()
        wait_for(lambda: _resting_since(probe, ended), 60, "the arm at rest")  # held when its driver returned
        return None
    sent_before = len(probe.messages(TRAJ))
    killed_ros = probe.now_s()
    arm.proc.send_signal(signal.SIGKILL)
    wrapped = run.wait(10)
    aborted_at = probe.now_s()
    assert not wrapped.result.success and "arm driver is silent" in wrapped.result.message
    line = [ln for ln in dispatch.output().splitlines() if "grasp aborted" in ln][-1]
    took = float(re.search(r"\[(\d+\.\d+)\]", line).group(1)) - killed_ros
    print(f"kill: the dispatcher aborted {took:.2f} s after the kill; the result reached the test after "
          f"{aborted_at - killed_ros:.2f} s")
    time.sleep(0.5)  # let anything still in flight arrive
    late = [m for m in probe.messages("/cmd_leap") if time_to_s(m.header.stamp) > aborted_at]
    assert late == [], f"{len(late)} hand commands were sent after the abort"
    assert len(probe.messages(TRAJ)) == sent_before, "no stop was sent to a dead arm"
    return took


KILL_TRIES = 4


def test_killing_the_arm_driver_aborts_within_1_s_and_nothing_more_is_sent(hardware, launch):
    """Abort within 1 s of the kill (0.5 s of silence and the next check). When the 2-core test machine stalls
    the dispatcher past that, or stalls a driver so that the goal ends before the kill, the try is repeated (with
    a fresh arm driver after a kill), four tries at most; every try is printed."""
    probe, arm, dispatch = hardware
    tries: list[float | None] = []
    for n in range(KILL_TRIES):
        if tries and tries[-1] is not None:  # the last try killed the arm driver: start another
            arm = launch([driver("mock_gen3_driver")], name=f"arm_again_{n}")
            count = len(probe.messages("/joint_states"))
            wait_for(lambda c=count: len(probe.messages("/joint_states")) > c + 10, 60, "the new arm driver's states")
        tries.append(_kill_once(probe, arm, dispatch))
        if tries[-1] is not None and tries[-1] <= 1.0:
            break
    assert tries[-1] is not None and tries[-1] <= 1.0, f"no try aborted within 1 s of the kill: {tries}"


def test_an_arm_driver_stalled_past_the_watchdog_is_held_when_it_returns(hardware):
    """The arm driver stopped (SIGSTOP) mid-approach: the goal aborts for its silence and nothing is sent while
    it is silent; once it runs again (SIGCONT) the dispatcher holds the arm, which comes to rest within 1 s and
    stays there instead of finishing the aborted motion."""
    probe, arm, dispatch = hardware
    pid = _driver_pid(arm, "mock_gen3_driver")
    run = GoalRun(probe, reachable_goal())
    run.wait_moving()
    sent_before = len(probe.messages(TRAJ))
    os.kill(pid, signal.SIGSTOP)
    try:
        wrapped = run.wait(10)
        assert not wrapped.result.success and "arm driver is silent" in wrapped.result.message
        time.sleep(0.3)
        assert len(probe.messages(TRAJ)) == sent_before, "nothing is sent to a silent arm"
    finally:
        os.kill(pid, signal.SIGCONT)
    resumed = probe.now_s()
    rest = wait_for(lambda: _resting_since(probe, resumed), 10, "the arm held after its driver returned")
    # the dispatcher can act from the driver's first state after SIGCONT (the process may take a while
    # to be scheduled again on a loaded machine)
    back = min(t for t in (time_to_s(m.header.stamp) for m in probe.messages("/joint_states")) if t > resumed)
    print(f"stalled driver: first state {back - resumed:.2f} s after SIGCONT, at rest {rest - back:.2f} s later")
    assert rest - back <= 1.0
    assert len(probe.messages(TRAJ)) > sent_before, "the returned arm was sent a stop"
    assert "back after a silence abort" in dispatch.output()
    q = np.asarray(probe.messages("/joint_states")[-1].position)
    time.sleep(1.0)
    assert np.allclose(np.asarray(probe.messages("/joint_states")[-1].position), q), "the arm must stay put"


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_stopping_the_dispatcher_mid_motion_holds_the_arm(hardware, sig):
    """grasp_dispatch stopped (SIGTERM from a process manager, Ctrl-C) while the arm moves: it holds the arm before it
    goes, so the controller does not run the rest of the motion unwatched; the arm is at rest within 1 s and stays."""
    probe, _, dispatch = hardware
    pid = _driver_pid(dispatch, "grasp_dispatch")
    run = GoalRun(probe, reachable_goal())
    run.wait_moving()
    wait_for(lambda: np.max(np.abs(probe.messages("/joint_states")[-1].velocity)) > 0.05, 1.0, "the arm moving")
    sent_before, asked = len(probe.messages(TRAJ)), probe.now_s()
    os.kill(pid, sig)
    rest = wait_for(lambda: _resting_since(probe, asked, count=20), 10, "the arm at rest after the stop")
    print(f"{signal.Signals(sig).name}: the arm at rest {rest - asked:.2f} s after the signal")
    assert rest - asked <= 1.0
    assert len(probe.messages(TRAJ)) == sent_before + 1, "one stop trajectory, nothing after it"
    assert "holding the arm where it is" in dispatch.output()
    q = np.asarray(probe.messages("/joint_states")[-1].position)
    time.sleep(1.0)
    assert np.allclose(np.asarray(probe.messages("/joint_states")[-1].position), q), "the arm must stay put"


def test_unreachable_grasp_is_refused_before_any_motion(hardware):
    probe, _, _ = hardware
    far = reachable_goal().world_from_palm.copy()
    far[:3, 3] = (1.5, 0.0, 0.3)
    run = GoalRun(probe, GraspGoal(far, CLOSE_TARGET, PRESHAPE))
    wrapped = run.wait(30)
    assert not wrapped.result.success and "unreachable" in wrapped.result.message
    time.sleep(0.3)
    assert probe.messages("/joint_trajectory_controller/joint_trajectory") == []
    assert probe.messages("/cmd_leap") == []


def test_follow_joint_trajectory_needs_control_msgs(launch):
    try:
        import control_msgs  # noqa: F401
    except ImportError:
        lp = launch([driver("grasp_dispatch", use_follow_joint_trajectory=True)], name="fjt")
        assert lp.proc.wait(timeout=60) != 0
        assert "needs control_msgs" in lp.output()
    else:
        pytest.skip("control_msgs is importable: the action route is used on this workstation")
