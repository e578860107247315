"""The intention node across processes: ParseIntention, the latched Instruction, bad input."""

from __future__ import annotations

import json
import random

import numpy as np
import pytest
from openai_server import ChatServer, Scripted
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from afforddex_core.intention.scenes import render_scene
from afforddex_core.perception.ros_formats import matrix_to_pose
from afforddex_msgs.msg import Instruction as InstructionMsg
from afforddex_msgs.srv import ParseIntention
from ros_fixtures import driver, wait_for

SERVICE = "/afforddex/parse_intention"
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
KEY = "sk-node-test-7d2e-never-logged"


def request(command: str, image: np.ndarray | None = None, pose: np.ndarray | None = None) -> ParseIntention.Request:
    req = ParseIntention.Request(command=command)
    if image is not None:
        h, w, _ = image.shape
        req.image.height, req.image.width, req.image.encoding, req.image.step = h, w, "rgb8", 3 * w
        req.image.data = image.tobytes()
    if pose is not None:
        (x, y, z), (qx, qy, qz, qw) = matrix_to_pose(pose)
        req.camera_pose.header.frame_id = "world"
        p, q = req.camera_pose.pose.position, req.camera_pose.pose.orientation
        p.x, p.y, p.z, q.x, q.y, q.z, q.w = x, y, z, qx, qy, qz, qw
    return req


@pytest.fixture
def rule_node(probe, launch):
    probe.collect(InstructionMsg, "/afforddex/instruction", LATCHED)
    launch([driver("intention")], name="intention")
    return probe


def test_parse_intention_answers_across_processes(rule_node):
    probe = rule_node
    res = probe.call(ParseIntention, SERVICE, request("pass me the knife safely"), timeout=60)
    assert res.success, res.message
    ins = res.instruction
    assert (ins.category, ins.intention, ins.part, ins.source) == ("knife", "handover", "blade", "rule")
    assert ins.sentence == "hand over the knife by contacting the blade" and "ms" in res.message
    latest = wait_for(lambda: probe.messages("/afforddex/instruction"), 10, "the latched Instruction")
    assert latest[-1].sentence == ins.sentence


def test_camera_pose_turns_the_viewers_left_into_the_world(rule_node):
    scene = render_scene("mug@left")  # a camera on the world's left (+y) looking at the mug
    res = rule_node.call(ParseIntention, SERVICE, request("lift the mug from the left", pose=scene.world_from_camera),
                         timeout=60)
    assert res.success and res.instruction.direction_view == "left"
    assert res.instruction.direction == "back"  # that camera's left is the world's +x
    v = res.instruction.direction_world
    assert (v.x, v.y, v.z) == (1.0, 0.0, 0.0)


def test_bad_commands_get_a_clear_unsuccessful_answer(rule_node):
    rng = random.Random(0)
    garbage = "".join(chr(rng.randrange(1, 0x2FF)) for _ in range(300))
    cases = {"": "empty", "x" * 10_000: "too_long", garbage: "binary", "Ich möchte die Tasse am Henkel nehmen":
             "not_english", "拿起杯子": "not_english"}
    for command, kind in cases.items():
        res = rule_node.call(ParseIntention, SERVICE, request(command), timeout=60)
        assert not res.success and res.message.startswith(kind), (command[:20], res.message)
    bad_image = request("grab the mug")
    bad_image.image.height, bad_image.image.width, bad_image.image.encoding = 10, 10, "rgb8"
    res = rule_node.call(ParseIntention, SERVICE, bad_image, timeout=30)
    assert not res.success and "bad_size" in res.message
    # and the node is still up
    assert rule_node.call(ParseIntention, SERVICE, request("grab the mug"), timeout=30).success


def test_mllm_backend_node_uses_the_server_and_never_logs_the_key(probe, launch, monkeypatch):
    server = ChatServer()
    try:
        monkeypatch.setenv("AFFORDDEX_NODE_TEST_KEY", KEY)
        reply = {"category": "mug", "intention": "lift", "part": "body", "direction": "left",
                 "reasoning": "the handle is on the image's left"}
        server.replies += [Scripted(json.dumps(reply)), Scripted(status=500)]
        lp = launch([driver("intention", backend="mllm", **{"mllm.base_url": server.base_url,
                                                               "mllm.model": "scripted", "mllm.timeout_s": 2.0,
                                                               "mllm.api_key_env": "AFFORDDEX_NODE_TEST_KEY"})],
                    name="intention_mllm")
        scene = render_scene("mug@front")
        res = probe.call(ParseIntention, SERVICE, request("pick up the mug from the side where its handle is",
                                                          scene.rgb, scene.world_from_camera), timeout=60, attempts=1)
        assert res.success and res.instruction.source == "mllm" and res.instruction.direction == "left"
        sent = server.requests[0]["body"]["messages"][-1]["content"]
        assert any(c["type"] == "image_url" for c in sent)
        res = probe.call(ParseIntention, SERVICE, request("hand me the knife"), timeout=60, attempts=1)
        assert res.success and res.instruction.source == "rule" and "HTTP 500" in res.message
        lp.stop()
        assert KEY not in lp.output()
    finally:
        server.close()
