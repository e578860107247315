"""Every afforddex_msgs interface round-trips between two processes."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Image, PointCloud2, PointField

from afforddex_msgs.action import ExecuteGrasp
from afforddex_msgs.msg import DexGrasp, Instruction, TrajectoryControllerStatus
from afforddex_msgs.srv import GenerateAffordance, ParseIntention, PlanGrasp
from afforddex_ros.action_client import ThreadSafeActionClient
from ros_fixtures import driver, wait_for


@pytest.fixture
def echo():
    proc = subprocess.Popen([sys.executable, str(Path(__file__).with_name("interface_echo_node.py"))],
                            stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "echo ready"
    yield proc
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=20) == 0


def cloud(n: int) -> PointCloud2:
    pts = np.random.default_rng(0).random((n, 4), dtype=np.float32)
    fields = [PointField(name=c, offset=4 * i, datatype=PointField.FLOAT32, count=1)
              for i, c in enumerate(("x", "y", "z", "affordance"))]
    msg = PointCloud2(height=1, width=n, fields=fields, is_bigendian=False, point_step=16, row_step=16 * n,
                      is_dense=True)
    msg.header.frame_id = "world"
    msg.data = pts.tobytes()
    return msg


def instruction() -> Instruction:
    ins = Instruction(category="mug", intention="use", part="handle", direction="left",
                      sentence="use the mug from the left by contacting the handle", confidence=0.9, source="rule")
    ins.direction_world.y = 1.0
    return ins


def test_parse_intention(probe, echo):
    req = ParseIntention.Request(command="hand me the mug", image=Image(width=640, height=480))
    req.camera_pose.header.frame_id = "wrist_camera"
    res = probe.call(ParseIntention, "/echo/parse_intention", req)
    assert res.success and res.message == "hand me the mug"
    assert res.instruction.category == "mug" and res.instruction.sentence == "640x480 wrist_camera"


def test_generate_affordance(probe, echo):
    req = GenerateAffordance.Request(instruction=instruction(), cloud=cloud(4096))
    res = probe.call(GenerateAffordance, "/echo/generate_affordance", req)
    assert res.message == req.instruction.sentence
    assert res.affordance.width == 4096 and bytes(res.affordance.data) == bytes(req.cloud.data)
    assert [f.name for f in res.affordance.fields] == ["x", "y", "z", "affordance"]


def test_plan_grasp(probe, echo):
    req = PlanGrasp.Request(command="pick up the mug", instruction=instruction(), cloud=cloud(100), num_grasps=3)
    res = probe.call(PlanGrasp, "/echo/plan_grasp", req)
    got, sent = res.instruction, req.instruction
    assert (got.category, got.intention, got.part, got.direction, got.sentence, got.source) == (
        sent.category, sent.intention, sent.part, sent.direction, sent.sentence, sent.source)
    assert got.confidence == pytest.approx(0.9) and got.direction_world.y == 1.0  # float32 on the wire
    assert [g.score for g in res.grasps] == [0.0, 1.0, 2.0]
    assert all(isinstance(g, DexGrasp) and g.header.frame_id == "world" for g in res.grasps)
    assert list(res.stage_names) == ["intention", "afm"] and list(res.stage_seconds) == [0.25, 0.5]


def test_execute_grasp_action(probe, echo):
    client = ThreadSafeActionClient(probe.node, ExecuteGrasp, "/echo/execute_grasp")
    assert client.wait_until_answered(timeout_sec=10)
    feedback = []
    goal = ExecuteGrasp.Goal(grasp=DexGrasp(hand_name="leap_right"), lift=True, lift_height=0.1)
    goal.grasp.wrist_pose.position.x = 0.42
    send = client.send_goal_async(goal, feedback_callback=lambda fb: feedback.append(fb.feedback))
    handle = wait_for(lambda: send.done() and send.result(), 10, "goal acceptance")
    assert handle.accepted
    result_future = handle.get_result_async()
    result = wait_for(lambda: result_future.done() and result_future.result(), 10, "the result").result
    assert result.success and result.lifted and result.message == "leap_right 0.42"
    assert result.max_tracking_error == pytest.approx(0.1)
    wait_for(lambda: len(feedback) == 2, 5, "two feedback messages")
    assert [f.phase for f in feedback] == ["approach", "grasp"]
    client.destroy()


def test_trajectory_controller_status_from_the_mock_arm(probe, launch):
    launch([driver("mock_gen3_driver")])
    qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    probe.collect(TrajectoryControllerStatus, "/joint_trajectory_controller/status", qos)
    status = wait_for(lambda: probe.messages("/joint_trajectory_controller/status"), 30, "a latched status")[-1]
    assert status.state == TrajectoryControllerStatus.IDLE
    assert list(status.joint_names) == [f"joint_{i}" for i in range(1, 7)] and len(status.actual_positions) == 6


def test_generated_python_imports_with_no_environment_variables():
    code = ("import afforddex_msgs.msg as m, afforddex_msgs.srv as s, afforddex_msgs.action as a; "
            "print(m.Instruction().confidence, s.PlanGrasp.Request().num_grasps, a.ExecuteGrasp.Goal().lift)")
    res = subprocess.run([sys.executable, "-c", code], env={}, capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    assert res.stdout.split() == ["0.0", "0", "False"]
