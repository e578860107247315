"""The optimisation's fast paths give plain autograd's values and gradients to the last bit: the
penetration terms whose backward visits only penetrating pairs, the points on the links with their
backward written out, and Adam by the fused kernel directly."""

from __future__ import annotations

import pytest
import torch

from afforddex_core.grasp.adam_steps import AdamSteps
from afforddex_core.hand.active_backward import SphereOverlap
from afforddex_core.hand.model import HandModel


@pytest.fixture(scope="module", params=["leap", "shadow"])  # all boxes (the analytic path); capsules and boxes
def hand(request) -> HandModel:
    return HandModel(request.param)


def _poses(hand: HandModel, b: int, seed: int):
    g = torch.Generator().manual_seed(seed)
    q = hand.lower + torch.rand(b, hand.n_dofs, generator=g) * (hand.upper - hand.lower)
    r6 = torch.randn(b, 6, generator=g)
    return r6, 0.02 * torch.randn(b, 3, generator=g), q


def test_near_penetration_matches_plain_autograd_bit_for_bit(hand):
    from afforddex_core.geometry.torch_rotations import rot6d_to_matrix

    r6, t, q = _poses(hand, 6, 1)
    with torch.no_grad():
        pose = hand.forward(r6, t, q)
        surface = hand.surface_points(pose)[0]
    points = surface[:, ::4] + 0.006 * torch.randn(surface[:, ::4].shape, generator=torch.Generator().manual_seed(2))
    cand = hand.nearest_shapes(pose, points, 4)
    weights = torch.rand(points.shape[:2], generator=torch.Generator().manual_seed(3))
    grads = []
    for fast in (False, True):
        leaves = [x.clone().requires_grad_(True) for x in (r6, t, q)]
        p = hand.forward_unchecked(rot6d_to_matrix(leaves[0]), leaves[1], leaves[2])
        depth = (hand.penetration_near(p, points, cand) if fast
                 else torch.relu(-hand.signed_distance_near(p, points, cand)))
        (depth * weights).sum().backward()
        grads.append((depth.detach(), [x.grad for x in leaves]))
    (plain, plain_g), (fast, fast_g) = grads
    inside = int((plain > 0).sum())
    assert 0 < inside < plain.numel()  # both kinds of points are there
    assert torch.equal(plain, fast)
    for a, b in zip(plain_g, fast_g, strict=False):
        assert torch.equal(a, b)


def test_a_cloud_outside_the_hand_gets_no_gradient(hand):
    r6, t, q = _poses(hand, 2, 4)
    pose = hand.forward(r6.requires_grad_(True), t, q)
    far = torch.full((2, 10, 3), 5.0)
    depth = hand.penetration_near(pose, far, hand.nearest_shapes(pose, far, 4))
    depth.sum().backward()
    assert torch.equal(depth, torch.zeros(2, 10)) and torch.equal(r6.grad, torch.zeros_like(r6))


def test_sphere_overlap_matches_plain_autograd_bit_for_bit(hand):
    r6, t, q = _poses(hand, 8, 5)
    q = hand.upper.expand(8, -1).clone()  # closed fingers: spheres overlap
    i, j = hand.sphere_pairs
    weights = torch.rand(8, generator=torch.Generator().manual_seed(6))
    with torch.no_grad():
        centres = hand.penetration_spheres(hand.forward(r6, t, q))[0]
    a, b = centres.clone().requires_grad_(True), centres.clone().requires_grad_(True)
    radii = hand.sphere_radius
    plain = torch.relu(radii[i] + radii[j] - (a.index_select(1, i) - a.index_select(1, j)).norm(dim=-1)).sum(-1)
    fast = SphereOverlap.apply(b, radii[i] + radii[j], i, j)
    (plain * weights).sum().backward()
    (fast * weights).sum().backward()
    assert (plain > 0).any() and torch.equal(plain, fast) and torch.equal(a.grad, b.grad)
    assert torch.equal(hand.self_penetration(hand.forward(r6, t, q)), fast.detach())


def test_adam_steps_match_torch_adam_fused_bit_for_bit():
    g = torch.Generator().manual_seed(7)
    start = [torch.randn(8, 3, generator=g), torch.randn(8, 6, generator=g), torch.randn(8, 16, generator=g)]
    lrs = [3e-4, 2e-3, 3e-3]
    target = [torch.randn(x.shape, generator=g) for x in start]

    def loss(params):
        return sum(((p - t) ** 2 * (1 + p.abs())).sum() for p, t in zip(params, target, strict=False))

    ref = [x.clone().requires_grad_(True) for x in start]
    opt = torch.optim.Adam([{"params": [p], "lr": lr} for p, lr in zip(ref, lrs, strict=False)], fused=True)
    ours = [x.clone().requires_grad_(True) for x in start]
    steps = AdamSteps(ours, lrs)
    for _ in range(30):
        opt.zero_grad(set_to_none=True)
        loss(ref).backward()
        opt.step()
        # a transposed gradient, as pytorch-kinematics' backward gives the joints
        grads = torch.autograd.grad(loss(ours), ours)
        steps.step([grads[0], grads[1], grads[2].T.contiguous().T])
    for a, b in zip(ref, ours, strict=False):
        assert torch.equal(a, b)
    with pytest.raises(ValueError, match="2 gradients for 3 tensors"):
        steps.step(grads[:2])
    with pytest.raises(ValueError, match="3 tensors but 2 step sizes"):
        AdamSteps(ours, lrs[:2])


def test_adam_steps_in_a_compiled_graph_match_torch_adam_to_rounding():
    """step_in_graph (the compiled optimisation's update, traced with its gradient) against torch's fused Adam:
    the same steps to float rounding, eager and as a torch.compile graph that updates the tensors in place."""
    g = torch.Generator().manual_seed(3)
    start = [torch.randn(8, 3, generator=g), torch.randn(8, 16, generator=g)]
    lrs = [3e-4, 3e-3]
    target = [torch.randn(x.shape, generator=g) for x in start]

    def loss(params):
        return sum(((p - t) ** 2 * (1 + p.abs())).sum() for p, t in zip(params, target, strict=True))

    def grads_of(params):
        return torch.func.grad(lambda *ps: loss(ps), argnums=(0, 1))(*params)

    def step(adam):
        adam.step_in_graph(grads_of(adam.params))

    ref = [x.clone().requires_grad_(True) for x in start]
    opt = torch.optim.Adam([{"params": [p], "lr": lr} for p, lr in zip(ref, lrs, strict=True)], fused=True)
    eager, compiled = AdamSteps([x.clone() for x in start], lrs), AdamSteps([x.clone() for x in start], lrs)
    compiled_step = torch.compile(step, fullgraph=True, dynamic=False)
    for _ in range(30):
        opt.zero_grad(set_to_none=True)
        loss(ref).backward()
        opt.step()
        step(eager)
        compiled_step(compiled)
    moved = max(float((a.detach() - x).abs().max()) for a, x in zip(ref, start, strict=True))
    assert moved > 1e-3  # the steps did something
    for a, b, c in zip(ref, eager.params, compiled.params, strict=True):
        torch.testing.assert_close(b, a.detach(), rtol=1e-5, atol=1e-6)
        torch.testing.assert_close(c, a.detach(), rtol=1e-5, atol=1e-6)


def test_body_points_gradient_matches_plain_autograd_bit_for_bit(hand):
    r6, t, q = _poses(hand, 5, 8)
    with torch.no_grad():
        links = hand.forward(r6, t, q).links
    a, b = links.clone().requires_grad_(True), links.clone().requires_grad_(True)
    from afforddex_core.hand.model import HandPose

    plain = HandModel._apply(a, hand._body_link, hand._body_local)
    fast = torch.cat(hand.body_points(HandPose(root=a[:, 0], links=b, joints=q)), dim=1)
    weights = torch.randn(plain.shape, generator=torch.Generator().manual_seed(9))
    (plain * weights).sum().backward()
    (fast * weights).sum().backward()
    assert torch.equal(plain, fast) and torch.equal(a.grad, b.grad)
