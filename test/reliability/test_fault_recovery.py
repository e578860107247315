"""Reliability: faults injected into a running suite. A driver killed or frozen mid-motion aborts ExecuteGrasp
within 1 s and nothing more is sent; a node restarted by the launcher is used again by the others without a
restart of theirs; the MLLM server going away falls back to the offline parser. Prints the figures."""

from __future__ import annotations

import os
import re
import signal
import time

import pytest
from openai_server import ChatServer, Scripted
from sensor_msgs.msg import JointState
from test_grasp_dispatch import FAST, TRAJ, GoalRun, reachable_goal
from test_planner_nodes import cloud_msg, mug_cloud
from trajectory_msgs.msg import JointTrajectory

from afforddex_msgs.srv import ParseIntention, PlanGrasp
from afforddex_ros.conversions import time_to_s
from ros_fixtures import driver, wait_for

DRIVERS = {"arm": ("mock_gen3_driver", "/joint_states", "arm driver is silent"),
           "hand": ("mock_leap_driver", "/leap_hand/joint_states", "hand driver is silent")}


@pytest.mark.parametrize("fault", ["kill", "freeze"])
@pytest.mark.parametrize("which", ["arm", "hand"])
def test_a_driver_killed_or_frozen_mid_motion_aborts_within_1_s(probe, launch, which, fault):
    """kill: SIGKILL of the driver process; freeze: SIGSTOP (the process hangs: no states, no commands taken).
    The abort time is the dispatcher's own log stamp of the abort minus the fault's. On this 2-core machine a
    stalled scheduler can delay the dispatcher, or starve a driver's state stream before the fault so that the goal
    ends (driver silent) before moving; such a run is repeated with fresh drivers, twice."""
    probe.collect(JointState, "/joint_states")
    probe.collect(JointState, "/leap_hand/joint_states")
    probe.collect(JointTrajectory, TRAJ)
    probe.collect(JointState, "/cmd_leap")
    dispatch = launch([driver("grasp_dispatch", silence_timeout_s=0.5, **FAST)], name="dispatch")
    took: list[float] = []
    stalled: list[str] = []
    for attempt in range(3):
        arm = launch([driver("mock_gen3_driver")], name=f"arm_{attempt}")
        hand = launch([driver("mock_leap_driver")], name=f"hand_{attempt}")
        victim = {"arm": arm, "hand": hand}[which]
        node, topic, reason = DRIVERS[which]
        count = len(probe.messages(topic))
        wait_for(lambda c=count, t=topic: len(probe.messages(t)) > c + 20, 60, f"the fresh {which} driver's states")
        pid = wait_for(lambda v=victim, n=node: v.child_pids().get(n), 30, "the driver's pid")
        run = GoalRun(probe, reachable_goal())
        if not run.moved():  # ended before any fault: only a starved (silent) driver may end it so
            message = run.result.result.message
            assert "driver is silent" in message, f"the goal ended before moving: {message}"
            stalled.append(message)
            arm.stop()
            hand.stop()
            continue
        sent_arm, sent_hand = len(probe.messages(TRAJ)), len(probe.messages("/cmd_leap"))
        fault_at = probe.now_s()
        os.kill(pid, signal.SIGKILL if fault == "kill" else signal.SIGSTOP)
        try:
            wrapped = run.wait(10)
            seen_at = probe.now_s()
            assert not wrapped.result.success and reason in wrapped.result.message, wrapped.result.message
            line = [ln for ln in dispatch.output().splitlines() if "grasp aborted" in ln][-1]
            took.append(float(re.search(r"\[(\d+\.\d+)\]", line).group(1)) - fault_at)
            time.sleep(0.5)  # whatever was still in flight arrives
            late_hand = [m for m in probe.messages("/cmd_leap")[sent_hand:] if time_to_s(m.header.stamp) > seen_at]
            late_arm = probe.messages(TRAJ)[sent_arm:]
            print(f"{which} {fault}: aborted {took[-1]:.2f} s after the fault ({wrapped.result.message}); "
                  f"sent after the abort: {len(late_arm)} arm trajectories, {len(late_hand)} hand commands")
            # nothing more to the faulted driver; a dead hand still leaves the arm to be stopped (a short braking
            # trajectory, resent at most twice), a dead arm leaves nothing to command
            assert (late_arm if which == "arm" else late_hand) == [], "commands were sent to a dead or frozen driver"
            assert late_hand == [] and len(late_arm) <= (0 if which == "arm" else 3)
            for stop in late_arm:
                assert len(stop.points) <= 2 and time_to_s(stop.points[-1].time_from_start) <= 0.5, stop
        finally:
            if fault == "freeze":
                os.kill(pid, signal.SIGKILL)  # a stopped process ignores SIGTERM
        arm.stop()
        hand.stop()
        if took[-1] <= 1.0:
            break
    assert took, f"every attempt's goal ended before moving: {stalled}"
    assert took[-1] <= 1.0, f"aborted {took} s after the fault (stalled before the fault: {stalled})"


def test_a_respawned_node_is_used_again_without_restarting_the_others(probe, launch):
    """intention and affordance die (SIGKILL) and come back by the launcher's respawn; grasp_generation's next
    PlanGrasp uses the new services (no in-process fallback note) and grasp_generation itself never restarted."""
    lp = launch([{**driver("intention"), "respawn": True, "respawn_delay_s": 0.5},
                 {**driver("affordance"), "respawn": True, "respawn_delay_s": 0.5},
                 driver("grasp_generation", optimize_iterations=5, service_timeout_s=60.0)], name="planning")
    cloud = cloud_msg(mug_cloud())

    def plan():
        return probe.call(PlanGrasp, "/afforddex/plan_grasp",
                          PlanGrasp.Request(command="pick up the mug by its handle", cloud=cloud, num_grasps=2),
                          timeout=240, attempts=1)

    wait_for(lambda: len(lp.child_pids()) == 3, 120, "three nodes")
    wait_for(lambda: "affordance ready" in lp.output() and "intention ready" in lp.output(), 240, "both services")
    first = plan()
    for _ in range(2):  # a server that has just said "ready" may not yet be in grasp_generation's graph
        if "not up" not in first.message:
            break
        time.sleep(1.0)
        first = plan()
    assert first.success and "not up" not in first.message, first.message
    before = lp.child_pids()
    for name in ("intention", "affordance"):
        os.kill(before[name], signal.SIGKILL)
    wait_for(lambda: lp.output().count("intention ready") >= 2 and lp.output().count("affordance ready") >= 2, 240,
             "both respawned services")
    time.sleep(1.0)  # the new servers' endpoints match
    after = lp.child_pids()
    again = plan()
    print(f"respawn: intention pid {before['intention']} -> {after['intention']}, affordance {before['affordance']} -> "
          f"{after['affordance']}, grasp_generation {before['grasp_generation']} -> {after['grasp_generation']}; "
          f"PlanGrasp after the respawn: {again.message}")
    assert after["intention"] != before["intention"] and after["affordance"] != before["affordance"]
    assert after["grasp_generation"] == before["grasp_generation"]
    assert again.success and "not up" not in again.message, again.message


def test_the_mllm_server_going_away_falls_back_to_the_offline_parser(probe, launch):
    server = ChatServer()
    reply = '{"category": "mug", "intention": "use", "part": "handle", "direction": ""}'
    server.replies += [Scripted(reply)] * 3  # a request resent before the node matched the probe is answered too
    lp = launch([driver("intention", backend="mllm", **{"mllm.base_url": server.base_url, "mllm.model": "scripted",
                                                         "mllm.timeout_s": 2.0})], name="intention_mllm")
    request = ParseIntention.Request(command="use the mug by its handle")
    wait_for(lambda: "intention ready" in lp.output(), 120, "the intention node")
    time.sleep(1.0)  # the probe's reply reader matched (a reply sent before is dropped by Fast DDS)
    up = probe.call(ParseIntention, "/afforddex/parse_intention", request, timeout=60, attempts=3)
    assert up.success and up.instruction.source == "mllm", up.message
    server.close()  # the server goes away: connections are refused from now on
    start = time.monotonic()
    gone = probe.call(ParseIntention, "/afforddex/parse_intention", request, timeout=60, attempts=1)
    took = time.monotonic() - start
    print(f"MLLM gone: answered in {took:.2f} s by the {gone.instruction.source} parser: {gone.message}")
    assert gone.success and gone.instruction.source == "rule" and "mllm" in gone.message.lower(), gone.message
    assert gone.instruction.category == "mug" and gone.instruction.part == "handle"
    assert "died" not in lp.output()
