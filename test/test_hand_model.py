"""HandModel: self-penetration, distances and their gradients, samples, bad input."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from afforddex_core.geometry.torch_rotations import matrix_to_rot6d
from afforddex_core.hand.benchmark import random_poses, sphere_object
from afforddex_core.hand.config import HandConfigError
from afforddex_core.hand.model import HandModel
from afforddex_core.hand.object_sdf import SdfGrid

F64 = torch.float64


@pytest.fixture(scope="module", params=["leap", "shadow"])
def hand(request) -> HandModel:
    return HandModel(request.param, dtype=F64)


def posed(model: HandModel, joints: torch.Tensor):
    b = joints.shape[0]
    return model.forward(torch.eye(3, dtype=F64).expand(b, 3, 3), torch.zeros(b, 3, dtype=F64), joints)


def test_open_and_pregrasp_are_free_fully_closed_is_not(hand):
    for name in ("open", "pregrasp"):
        assert hand.self_penetration(posed(hand, hand.named_pose(name))).item() == 0.0, name
    assert hand.self_penetration(posed(hand, hand.named_pose("closed"))).item() > 0.005


def test_leap_fully_closed_fingers_hit_the_palm():
    model = HandModel("leap", dtype=F64)
    for finger in range(3):  # close one finger at a time: its distal link reaches into the palm
        q = model.named_pose("open")
        q[0, 4 * finger + 1: 4 * finger + 4] = model.upper[4 * finger + 1: 4 * finger + 4]
        pose = posed(model, q)
        centres, radii = model.penetration_spheres(pose)
        i, j = model.sphere_pairs
        overlap = torch.relu(radii[i] + radii[j] - (centres[:, i] - centres[:, j]).norm(dim=-1))[0]
        hit = {tuple(sorted((model.link_names[model.sphere_link[a]], model.link_names[model.sphere_link[b]])))
               for a, b, o in zip(i.tolist(), j.tolist(), overlap.tolist(), strict=True) if o > 0}
        distal = ["if_ds", "mf_ds", "rf_ds"][finger]
        assert tuple(sorted(("palm", distal))) in hit, hit


def test_surface_cloud_is_fixed_size_on_the_surface_with_unit_normals(hand):
    pose = posed(hand, hand.named_pose("pregrasp"))
    pts, nrm, link = hand.surface_points(pose)
    assert pts.shape == (1, 2048, 3) and nrm.shape == (1, 2048, 3) and link.shape == (2048,)
    assert torch.allclose(nrm.norm(dim=-1), torch.ones(1, 2048, dtype=F64), atol=1e-9)
    d = hand.signed_distance(pose, pts[0])  # the hand's own surface lies on its zero level set, except
    assert d.max() < 1e-6 and (d.abs() < 1e-6).double().mean() > 0.75  # where links overlap at their joints
    # a point pushed along its normal is outside; pushed against it, inside
    assert (hand.signed_distance(pose, (pts + 1e-3 * nrm)[0]) > 5e-4).double().mean() > 0.75
    assert (hand.signed_distance(pose, (pts - 1e-3 * nrm)[0]) < 0).double().mean() > 0.9
    assert len(set(link.tolist())) >= 10, "points should cover the links"


def test_contact_candidates_face_the_pad_side(hand):
    pose = posed(hand, hand.named_pose("open"))
    pts, nrm = hand.contact_candidates(pose)
    assert pts.shape == (1, hand.config.contact_count, 3)
    links = {hand.link_names[i] for i in hand.contact_link.tolist()}
    assert links <= set(hand.config.contact_links) and len(links) >= 6
    # in the open pose the pads face the palmar side of the palm frame
    palmar = torch.tensor([0.0, 0.0, -1.0] if hand.name == "leap_right" else [0.0, -1.0, 0.0], dtype=F64)
    fingers = [k for k, li in enumerate(hand.contact_link.tolist()) if not hand.link_names[li].startswith("th")]
    assert (nrm[0, fingers] @ palmar).min() > 0.5


def test_fingertips_follow_root_rotation_and_translation(hand):
    q = hand.named_pose("pregrasp")
    base = hand.fingertips(posed(hand, q))[0]
    rot = torch.tensor([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], dtype=F64)
    t = torch.tensor([0.1, -0.2, 0.3], dtype=F64)
    moved = hand.fingertips(hand.forward(matrix_to_rot6d(rot)[None], t[None], q))[0]
    assert torch.allclose(moved, base @ rot.T + t, atol=1e-12)


def test_depth_below_a_plane_is_how_far_the_lowest_sphere_reaches_under_it(hand):
    q = hand.named_pose("pregrasp")
    centres, radius = hand.penetration_spheres(posed(hand, q))
    lowest = float((centres[..., 2] - radius).min())
    for lift in (0.0, 0.004, 0.02):
        pose = hand.forward(torch.eye(3, dtype=F64)[None], torch.tensor([[0.0, 0.0, lift]], dtype=F64), q)
        for depth in (0.0, 0.003, 0.01):
            assert hand.depth_below(pose, lowest + lift + depth).item() == pytest.approx(depth, abs=1e-12)
        assert hand.depth_below(pose, lowest + lift - 0.01).item() == 0.0  # above the plane: no depth


def test_joint_limit_penalty(hand):
    q = hand.named_pose("open")
    assert hand.joint_limit_penalty(q).item() == 0.0
    q[0, 1] = hand.upper[1] + 0.25
    assert hand.joint_limit_penalty(q).item() == pytest.approx(0.25)


def _fd_check(fn, tensors, eps=1e-6, tol=1e-5):
    for t in tensors:
        t.requires_grad_(True)
    loss = fn()
    grads = torch.autograd.grad(loss, tensors)
    for t, g in zip(tensors, grads, strict=True):
        assert torch.isfinite(g).all() and g.abs().max() > 0, "no gradient flows"
        flat = t.detach().clone().reshape(-1)
        for k in np.random.default_rng(0).choice(flat.numel(), size=min(6, flat.numel()), replace=False):
            plus, minus = flat.clone(), flat.clone()
            plus[k] += eps
            minus[k] -= eps
            with torch.no_grad():
                orig = t.data.clone()
                t.data = plus.reshape(t.shape)
                lp = fn()
                t.data = minus.reshape(t.shape)
                lm = fn()
                t.data = orig
            numeric = (lp - lm) / (2 * eps)
            assert abs(numeric - g.reshape(-1)[k]) < tol + 1e-3 * abs(numeric), (k, numeric.item(), g.reshape(-1)[k].item())


def test_gradients_of_hand_object_distance_match_finite_differences(hand):
    pts, nrm = sphere_object(800, radius=0.035)
    obj = torch.tensor(pts, dtype=F64)
    rot, trans, q = random_poses(hand, 3, seed=4)
    trans = trans + torch.tensor([0.02, 0.0, -0.02], dtype=F64)

    def loss():  # penetration of the object into the hand plus a smooth attraction term
        d = hand.signed_distance(hand.forward(rot, trans, q), obj)
        return torch.relu(-d).sum() + torch.exp(-d / 0.01).mean()

    _fd_check(loss, [rot, trans, q])


def test_gradients_through_an_object_sdf_grid(hand):
    pts, nrm = sphere_object(2000, radius=0.04)
    sdf = SdfGrid.from_function(lambda p: np.linalg.norm(p - np.array([0.05, 0.0, -0.06]), axis=1) - 0.04,
                                (-0.15, -0.2, -0.25), (0.25, 0.2, 0.15), resolution=96, dtype=F64)
    rot, trans, q = random_poses(hand, 2, seed=5)

    trans = trans + torch.tensor([0.03, 0.0, -0.03], dtype=F64)

    def loss():
        d = hand.distance_to_sdf(hand.forward(rot, trans, q), sdf)
        return torch.sigmoid(-d / 0.01).sum() + d.mean()

    _fd_check(loss, [rot, trans, q], eps=1e-6, tol=1e-4)


def test_sdf_grid_from_points_matches_the_true_sphere():
    pts, nrm = sphere_object(4096, radius=0.04)
    sdf = SdfGrid.from_points(pts, nrm, resolution=64, dtype=F64)
    q = torch.tensor(pts * 1.3 + np.array([0.05, 0.0, -0.06]) * -0.3, dtype=F64)  # 1.2 cm outside
    truth = np.linalg.norm(q.numpy() - np.array([0.05, 0.0, -0.06]), axis=1) - 0.04
    assert np.abs(sdf.query(q).numpy() - truth).max() < 3e-3
    inside = torch.tensor([[0.05, 0.0, -0.06]], dtype=F64)
    assert sdf.query(inside).item() < -0.03


def test_mesh_export_contains_the_fingertips(hand):
    pose = posed(hand, hand.named_pose("pregrasp"))
    mesh = hand.mesh(pose)
    tips = hand.fingertips(pose)[0].numpy()
    lo, hi = mesh.bounds
    assert np.all(tips > lo - 0.01) and np.all(tips < hi + 0.01) and len(mesh.faces) > 500
    with pytest.raises(IndexError):
        hand.mesh(pose, 3)


@pytest.mark.parametrize(
    "make, error, match",
    [
        (lambda m: (torch.zeros(2, 6, dtype=F64), torch.zeros(2, 3, dtype=F64), torch.zeros(2, m.n_dofs - 1, dtype=F64)),
         ValueError, r"joints of .* must have shape \(B, \d+\)"),
        (lambda m: (torch.zeros(2, 6, dtype=F64), torch.full((2, 3), float("nan"), dtype=F64), torch.zeros(2, m.n_dofs, dtype=F64)),
         ValueError, "translation contains NaN"),
        (lambda m: (torch.zeros(2, 6, dtype=F64), torch.zeros(2, 3, dtype=F64), torch.zeros(2, m.n_dofs, dtype=torch.int64)),
         TypeError, "floating-point"),
        (lambda m: (torch.zeros(2, 4, dtype=F64), torch.zeros(2, 3, dtype=F64), torch.zeros(2, m.n_dofs, dtype=F64)),
         ValueError, r"rotation \(rot6d\) must have shape"),
        (lambda m: (np.zeros((2, 6)), torch.zeros(2, 3, dtype=F64), torch.zeros(2, m.n_dofs, dtype=F64)),
         TypeError, "must be a torch.Tensor"),
        (lambda m: (torch.zeros(2, 6, dtype=F64), torch.zeros(3, 3, dtype=F64), torch.zeros(2, m.n_dofs, dtype=F64)),
         ValueError, "batch sizes differ"),
    ],
)
def test_bad_input_raises_a_clear_error(hand, make, error, match):
    with pytest.raises(error, match=match):
        hand.forward(*make(hand))


def test_unknown_hand_and_bad_points():
    with pytest.raises(HandConfigError, match="unknown hand 'allegro'"):
        HandModel("allegro")
    with pytest.raises(TypeError, match="float32 or float64"):
        HandModel("leap", dtype=torch.float16)
    model = HandModel("leap")
    pose = model.forward(torch.eye(3)[None], torch.zeros(1, 3), model.named_pose("open"))
    with pytest.raises(ValueError, match="shape"):
        model.signed_distance(pose, torch.zeros(10, 2))
    with pytest.raises(ValueError, match="NaN"):
        model.signed_distance(pose, torch.full((10, 3), float("inf")))
    with pytest.raises(KeyError, match="no pose 'fist'"):
        model.named_pose("fist")


def test_near_shape_signed_distance_matches_the_full_one(hand):
    """The optimisation's distance (each point against its nearest few shapes) equals the full signed
    distance for every point inside the hand and within 2 mm of it near the surface."""
    torch.manual_seed(3)
    b = 4
    lo, hi = hand.lower, hand.upper
    q = lo + torch.rand(b, hand.n_dofs, dtype=hand.dtype) * (hi - lo)
    pose = hand.forward(torch.randn(b, 6, dtype=hand.dtype), torch.zeros(b, 3, dtype=hand.dtype), q)
    surface = hand.surface_points(pose)[0]
    pts = surface[:, ::8] + 0.01 * torch.randn_like(surface[:, ::8])
    full = hand.signed_distance(pose, pts)
    near = hand.signed_distance_near(pose, pts, hand.nearest_shapes(pose, pts, 6))
    inside = full < 0
    assert inside.any()
    assert torch.allclose(near[inside], full[inside], atol=1e-6)
    assert (near - full)[full < 0.01].abs().max() < 2e-3
    assert torch.all(near >= full - 1e-6)  # never deeper than the truth


def test_body_points_and_the_unchecked_forward_agree_with_the_separate_calls(hand):
    torch.manual_seed(3)
    b = 3
    rot = torch.linalg.qr(torch.randn(b, 3, 3, dtype=F64))[0]
    rot = rot * torch.linalg.det(rot)[:, None, None]  # proper rotations
    trans, q = torch.randn(b, 3, dtype=F64) * 0.1, hand.lower + torch.rand(b, hand.n_dofs, dtype=F64) * (hand.upper - hand.lower)
    pose = hand.forward(rot, trans, q)
    fast = hand.forward_unchecked(rot, trans, q)
    assert torch.allclose(pose.links, fast.links, atol=1e-12) and torch.allclose(pose.root, fast.root)
    # the root link's chain frame is fixed for both hands, so forward takes the one-product path; the
    # general path (root frame inverted per pose) gives the same links
    assert hand._root_inverse is not None
    saved, hand._root_inverse = hand._root_inverse, None
    try:
        general = hand.forward(rot, trans, q)
    finally:
        hand._root_inverse = saved
    assert torch.allclose(general.links, pose.links, atol=1e-12)
    contacts, tips, centres = hand.body_points(pose)
    assert torch.allclose(contacts, hand.contact_candidates(pose)[0], atol=1e-12)
    assert torch.allclose(tips, hand.fingertips(pose), atol=1e-12)
    assert torch.allclose(centres, hand.penetration_spheres(pose)[0], atol=1e-12)
    assert torch.allclose(hand.self_penetration(pose, centres), hand.self_penetration(pose))
