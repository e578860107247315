"""Grasp conversions: DexGYS's 28-D Shadow vector and the LEAP driver convention."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from afforddex_core.geometry.rotations import axis_angle_to_matrix
from afforddex_core.grasp.convert import from_dexgys, leap_driver_command, leap_from_driver, to_dexgys
from afforddex_core.hand.model import HandModel
from afforddex_core.robots.leap_hand import LEAP_HAND
from afforddex_core.robots.shadow_hand import SHADOW_CANONICAL, SHADOW_JOINTS
from afforddex_core.types import DexGrasp


def test_dexgys_round_trip_and_normalisation():
    rng = np.random.default_rng(0)
    for _ in range(50):
        v = np.concatenate([rng.uniform(-0.2, 0.2, 3), rng.normal(size=3) * 0.8,
                            rng.uniform(SHADOW_JOINTS.lower, SHADOW_JOINTS.upper)])
        g = from_dexgys(v)
        assert g.hand == "shadow" and g.joint_names == SHADOW_JOINTS.names
        assert np.allclose(to_dexgys(g), v, atol=1e-9)
        assert np.allclose(to_dexgys(g, normalised=True)[:3] * 0.22, v[:3])
        assert np.allclose(from_dexgys(to_dexgys(g, normalised=True), normalised=True).translation, v[:3])


def test_dexgys_grasp_poses_the_shadow_hand_model():
    v = np.concatenate([[0.01, -0.02, 0.1], [0.0, 0.0, math.pi / 2], SHADOW_CANONICAL])
    g = from_dexgys(v)
    model = HandModel("shadow", dtype=torch.float64)
    pose = model.forward(torch.tensor(g.rotation)[None], torch.tensor(g.translation)[None], torch.tensor(g.joints)[None])
    base = model.forward(torch.eye(3, dtype=torch.float64)[None], torch.zeros(1, 3, dtype=torch.float64),
                         torch.tensor(g.joints)[None])
    rot = axis_angle_to_matrix([0, 0, math.pi / 2])
    expected = model.fingertips(base)[0].numpy() @ rot.T + g.translation
    assert np.allclose(model.fingertips(pose)[0].numpy(), expected)


def test_leap_driver_round_trip_in_motor_order():
    q = np.linspace(-0.3, 1.2, 16)
    g = DexGrasp("leap_right", np.eye(3), np.zeros(3), q, LEAP_HAND.names)
    cmd = leap_driver_command(g)
    assert np.allclose(cmd, q + math.pi)
    assert np.allclose(leap_from_driver(cmd).joints, q)
    shuffled = DexGrasp("leap_right", np.eye(3), np.zeros(3), q[::-1], LEAP_HAND.names[::-1])
    assert np.allclose(leap_driver_command(shuffled), q + math.pi)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: from_dexgys(np.zeros(27)), "28 values"),
        (lambda: from_dexgys(np.full(28, np.nan)), "NaN"),
        (lambda: leap_from_driver(np.zeros(15)), "16 positions"),
        (lambda: to_dexgys(DexGrasp("leap_right", np.eye(3), np.zeros(3), np.zeros(16), LEAP_HAND.names)), "Shadow"),
        (lambda: leap_driver_command(from_dexgys(np.zeros(28))), "not a LEAP grasp"),
        (lambda: DexGrasp("leap_right", np.eye(3) * 2, np.zeros(3), np.zeros(16), LEAP_HAND.names), "rotation"),
        (lambda: DexGrasp("leap_right", np.eye(3), np.zeros(3), np.zeros(15), LEAP_HAND.names), "16 finite"),
    ],
)
def test_bad_grasps_are_refused(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_named_joint_values_follow_the_asked_order_and_refuse_what_is_missing():
    from sensor_msgs.msg import JointState

    from afforddex_ros.conversions import named_joint_values

    msg = JointState(name=["b", "a", "c"], position=[2.0, 1.0, 3.0], velocity=[0.2])
    assert named_joint_values(msg, ["a", "b", "c"]).tolist() == [1.0, 2.0, 3.0]
    with pytest.raises(ValueError, match="position lacks joints"):
        named_joint_values(msg, ["a", "d"])
    with pytest.raises(ValueError, match="velocity lacks joints"):
        named_joint_values(msg, ["a"], "velocity")  # "a" is second; one velocity only
