"""Q1 (DexGraspNet's epsilon metric) and sample diversity: known contact sets, the penetration rule, and
the sanity check that dataset grasps score above random hand poses."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from afforddex_core.data.builder.rebuild import object_from_record
from afforddex_core.eval.diversity import chordal_mean, grasp_diversity
from afforddex_core.eval.force_closure import Q1Config, grasp_q1, hand_contacts, q1_of_contacts
from afforddex_core.eval.grasp_metrics import max_penetration
from afforddex_core.geometry.rotations import quat_to_matrix
from afforddex_core.hand.model import HandModel

RELEASE = Path(__file__).resolve().parents[1] / "dataset" / "release"
AXES = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=float)


def test_six_contacts_around_a_ball_are_force_closure():
    points, normals = 0.05 * AXES, AXES  # outward normals of a ball of radius 5 cm
    q1 = q1_of_contacts(points, normals, np.zeros(3))
    assert q1 > 0.1
    # friction is what resists torque here: with less of it the ball is held more weakly
    assert 0.0 < q1_of_contacts(points, normals, np.zeros(3), Q1Config(mu=0.2)) < q1


def test_one_finger_and_two_opposite_point_contacts_are_not_force_closure():
    assert q1_of_contacts(0.05 * AXES[:1], AXES[:1], np.zeros(3)) == 0.0
    # two antipodal contacts cannot resist a torque about the line through them
    assert q1_of_contacts(0.05 * AXES[:2], AXES[:2], np.zeros(3)) == 0.0
    assert q1_of_contacts(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(3)) == 0.0
    # four contacts all on one side of the ball push it away: the origin is on the hull, not inside
    side = np.array([[1, 0.2, 0], [1, -0.2, 0], [1, 0, 0.2], [1, 0, -0.2]])
    side /= np.linalg.norm(side, axis=1, keepdims=True)
    assert q1_of_contacts(0.05 * side, side, np.zeros(3)) == 0.0


def test_contacts_are_one_per_touching_link_and_far_links_do_not_count():
    obj = 0.05 * np.vstack([AXES, AXES * 0.999])
    normals = np.vstack([AXES, AXES])
    hand = np.array([[0.055, 0, 0], [0.058, 0.001, 0], [-0.054, 0, 0], [0, 0.2, 0]])  # links 0, 0, 1, 2
    points, n = hand_contacts(hand, np.array([0, 0, 1, 2]), obj, normals)
    assert len(points) == 2  # link 2 is 15 cm away
    np.testing.assert_allclose(points[0], [0.05, 0, 0])
    np.testing.assert_allclose(n[1], [-1, 0, 0])


def _object_and_grasps(name: str):
    record = json.loads((RELEASE / "objects" / f"{name}.json").read_text())
    obj = object_from_record(record["object"])
    grasps = record["grasps"][:8]
    rot = torch.tensor(np.stack([quat_to_matrix(g["quat_wxyz"]) for g in grasps]))
    return obj, rot, torch.tensor([g["translation"] for g in grasps]), torch.tensor([g["joints"] for g in grasps])


def test_dataset_grasps_score_above_random_hand_poses():
    obj, rot, trans, joints = _object_and_grasps("mug_000")
    hand = HandModel("leap_right", dtype=torch.float64)
    surface, normals, _ = obj.surface(4096, seed=0)
    centre = 0.5 * (surface.min(0) + surface.max(0))

    def q1(r, t, q):
        pose = hand.forward(r, t, q)
        pen = max_penetration(hand, pose, torch.tensor(surface)).numpy()
        pts, _, links = hand.surface_points(pose)
        return grasp_q1(pts.detach().numpy(), links.numpy(), surface, normals, centre, pen)

    gen = torch.Generator().manual_seed(0)
    b = rot.shape[0]
    random_rot = torch.linalg.qr(torch.randn(b, 3, 3, generator=gen, dtype=torch.float64))[0]
    random_rot = random_rot * torch.det(random_rot)[:, None, None]  # proper rotations
    random_t = torch.tensor(centre) + 0.08 * (torch.rand(b, 3, generator=gen, dtype=torch.float64) - 0.5)
    random_q = hand.lower + (hand.upper - hand.lower) * torch.rand(b, hand.n_dofs, generator=gen, dtype=torch.float64)
    ours, random = q1(rot, trans, joints), q1(random_rot, random_t, random_q)
    assert ours.mean() > random.mean() + 0.01, (ours, random)
    assert (ours > 0).sum() >= b // 2, ours


def test_q1_is_zero_past_5_mm_of_penetration():
    pts = np.tile(0.055 * AXES, (2, 1, 1))
    links = np.arange(6)
    out = grasp_q1(pts, links, 0.05 * AXES, AXES, np.zeros(3), np.array([0.001, 0.006]))
    assert out[0] > 0 and out[1] == 0.0


def test_diversity_of_identical_and_spread_samples():
    r = np.tile(np.eye(3), (4, 1, 1))
    d = grasp_diversity(r, np.zeros((4, 3)), np.zeros((4, 16)))
    assert d.translation_cm == d.rotation_deg == d.joints_deg == 0.0
    t = np.array([[0.0, 0, 0], [0.02, 0, 0], [0.0, 0.02, 0], [0.02, 0.02, 0]])  # x and y spread by 1 cm
    q = np.zeros((4, 16))
    q[:, 0] = np.radians([-10.0, 10.0, -10.0, 10.0])
    angles = np.radians([-5.0, 5.0, -5.0, 5.0])
    rz = np.stack([[[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]] for a in angles])
    d = grasp_diversity(rz, t, q)
    assert d.translation_cm == pytest.approx(2.0 / 3.0)
    assert d.rotation_deg == pytest.approx(5.0 / 3.0)
    assert d.joints_deg == pytest.approx(10.0 / 16.0)
    np.testing.assert_allclose(chordal_mean(rz), np.eye(3), atol=1e-12)


def test_diversity_refuses_mismatched_samples():
    with pytest.raises(ValueError, match="same number"):
        grasp_diversity(np.tile(np.eye(3), (2, 1, 1)), np.zeros((3, 3)), np.zeros((2, 16)))
