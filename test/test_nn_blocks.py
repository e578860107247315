"""Network blocks: point operations, PointNet++, Perceiver IO, flow matching, the grasp coder, metrics."""

from __future__ import annotations

import math

import pytest
import torch

from afforddex_core.affordance.afm import AffordanceFlow, AFMConfig
from afforddex_core.affordance.metrics import point_iou
from afforddex_core.grasp.encoding import GraspCoder
from afforddex_core.grasp.gfm import GraspFlow
from afforddex_core.nn.flow import euler_sample, interpolate, mean_estimate, one_step_estimate, velocity_target
from afforddex_core.nn.perceiver import PerceiverIO
from afforddex_core.nn.point_ops import (
    ball_query,
    farthest_point_loop,
    farthest_point_sample,
    gather,
    three_nn_interpolate,
)
from afforddex_core.nn.pointnet2 import PointNet2Segmenter, PointNet2Tokens


def test_farthest_point_sample_spreads_and_is_deterministic():
    torch.manual_seed(0)
    pts = torch.cat([torch.randn(1, 500, 3) * 0.01, torch.randn(1, 4, 3) * 0.01 + 1.0], dim=1)  # 4 far outliers
    idx = farthest_point_sample(pts, 2)
    assert idx[0, 0] == 0 and idx[0, 1] >= 500  # the second sample is one of the far cluster
    assert torch.equal(idx, farthest_point_sample(pts, 2))
    with pytest.raises(ValueError, match="cannot sample"):
        farthest_point_sample(pts, 600)


def test_the_cpu_farthest_point_sample_picks_what_the_torch_loop_picks():
    gen = torch.Generator().manual_seed(0)
    for n, count in ((1024, 256), (256, 64), (4096, 512), (50, 50)):
        pts = torch.rand(3, n, 3, generator=gen) * 0.2 - 0.1  # no exact ties
        got = farthest_point_sample(pts, count)
        assert got.dtype == torch.int64 and torch.equal(got, farthest_point_loop(pts, count)), (n, count)
    double = torch.rand(2, 300, 3, generator=gen, dtype=torch.float64)  # not float32: the loop itself
    assert torch.equal(farthest_point_sample(double, 40), farthest_point_loop(double, 40))


def test_ball_query_stays_inside_the_radius_and_pads_with_the_nearest():
    pts = torch.tensor([[[0.0, 0, 0], [0.01, 0, 0], [0.5, 0, 0]]])
    idx = ball_query(pts, pts[:, :1], radius=0.05, count=4)
    assert idx.shape == (1, 1, 4)
    assert set(idx.flatten().tolist()) == {0, 1}  # the far point is never grouped


def test_three_nn_interpolation_reproduces_source_values():
    src = torch.rand(2, 10, 3)
    feat = torch.rand(2, 10, 5)
    out = three_nn_interpolate(src, src, feat)
    assert torch.allclose(out, feat, atol=1e-4)
    assert gather(feat, torch.tensor([[1, 2], [0, 0]])).shape == (2, 2, 5)


def test_pointnet2_shapes_and_permutation_equivariance():
    torch.manual_seed(0)
    net = PointNet2Segmenter().eval()
    pts = torch.rand(2, 300, 3) * 0.1
    out = net(pts)
    assert out.shape == (2, 300, net.out_features)
    perm = torch.randperm(300)
    # FPS starts at the first point, so permute all but it: features follow their points
    perm = torch.cat([torch.tensor([0]), perm[perm != 0]])
    assert torch.allclose(net(pts[:, perm]), out[:, perm], atol=1e-4)
    centres, tokens = PointNet2Tokens()(pts)
    assert centres.shape[:2] == tokens.shape[:2] and tokens.shape[-1] == 128


def test_perceiver_io_maps_inputs_to_the_query_shape():
    p = PerceiverIO(latent_dim=32, input_dim=16, query_dim=32, depth=1, heads=2)
    out = p(torch.rand(3, 4, 32), torch.rand(3, 50, 16), torch.rand(3, 7, 32))
    assert out.shape == (3, 7, 32)


def test_flow_matching_identities_and_euler_exactness():
    x0, x1, t = torch.randn(5, 3), torch.randn(5, 3), torch.rand(5)
    x_t = interpolate(x0, x1, t)
    v = velocity_target(x0, x1)
    assert torch.allclose(one_step_estimate(x_t, t, v), x1, atol=1e-6)
    # the straight-path velocity field of a single target is integrated exactly by Euler steps
    target = torch.tensor([[1.0, -2.0, 0.5]])
    out = euler_sample(lambda x, tt: (target - x) / (1 - tt[:, None]).clamp_min(1e-6), torch.zeros(1, 3), 4)
    assert torch.allclose(out, target, atol=1e-5)
    with pytest.raises(ValueError):
        euler_sample(lambda x, tt: x, x0, 0)


def test_the_mean_estimate_is_the_one_step_estimate_from_the_noise_at_time_zero():
    # for targets drawn around a mean m with the noise independent of them, the L2-optimal velocity at t = 0 is
    # m - x0, and the estimate returns m whatever the noise
    m = torch.tensor([[0.3, -0.7, 0.1]])
    seen: list[torch.Tensor] = []

    def field(x: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        seen.append(t)
        return m - x

    for seed in (0, 1):
        x0 = torch.randn(4, 3, generator=torch.Generator().manual_seed(seed))
        assert torch.allclose(mean_estimate(field, x0), m.expand(4, -1))
    assert all(torch.equal(t, torch.zeros(4)) for t in seen) and len(seen) == 2  # one pass, at t = 0


def test_an_afm_with_the_mean_map_makes_it_in_one_network_pass():
    torch.manual_seed(0)
    afm = AffordanceFlow(AFMConfig(text_dim=8, mean_map=True)).eval()
    pts, text, direction = torch.rand(1, 128, 3) * 0.1, torch.rand(1, 8), torch.zeros(1, 6)
    calls: list[float] = []
    flow_velocity = afm.velocity

    def counted(local, scene, x_t, t, text, direction):
        calls.append(float(t[0]))
        return flow_velocity(local, scene, x_t, t, text, direction)

    afm.velocity = counted
    gen = torch.Generator().manual_seed(3)
    a = afm.sample(pts, text, direction, 10, gen)
    assert calls == [0.0] and a.shape == (1, 128) and 0 <= a.min() and a.max() <= 1
    local, scene = afm.encode_scene(pts)
    x0 = afm.cfg.temperature * torch.randn((1, 128), generator=torch.Generator().manual_seed(3))
    expect = ((x0 + flow_velocity(local, scene, x0, torch.zeros(1), text, direction) + 1) / 2).clamp(0, 1)
    assert torch.allclose(a, expect, atol=1e-6)


def test_grasp_coder_round_trip():
    lower, upper = -torch.ones(16), torch.ones(16) * 2
    coder = GraspCoder(lower, upper)
    a = torch.tensor(0.7)
    rot = torch.tensor([[[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1.0]]])
    t, q, origin = torch.tensor([[0.5, 0.1, 0.2]]), torch.rand(1, 16), torch.tensor([[0.45, 0.0, 0.0]])
    x = coder.encode(rot, t, q, origin)
    assert x.shape == (1, 25)
    r2, t2, q2 = coder.decode(x, origin)
    assert torch.allclose(r2, rot, atol=1e-6) and torch.allclose(t2, t, atol=1e-6) and torch.allclose(q2, q, atol=1e-6)


def test_point_iou():
    gt = torch.tensor([[1.0, 1.0, 0.0, 0.0]])
    assert point_iou(torch.tensor([[1.0, 0.0, 0.0, 0.0]]), gt).item() == pytest.approx(0.5)
    assert point_iou(torch.zeros(1, 4), torch.zeros(1, 4)).item() == 1.0
    with pytest.raises(ValueError):
        point_iou(torch.zeros(1, 3), gt)


def test_models_sample_in_range_and_shape():
    torch.manual_seed(0)
    afm = AffordanceFlow(AFMConfig(text_dim=8)).eval()
    pts = torch.rand(2, 256, 3) * 0.1
    a = afm.sample(pts, torch.rand(2, 8), torch.zeros(2, 6), steps=3)
    assert a.shape == (2, 256) and a.min() >= 0 and a.max() <= 1
    from afforddex_core.grasp.gfm import GFMConfig

    gfm = GraspFlow(GFMConfig(text_dim=8)).eval()
    x, origin = gfm.sample(pts, a, torch.rand(2, 8), torch.zeros(2, 6), count=3, steps=2)
    assert x.shape == (6, 25) and origin.shape == (6, 3)


def test_afm_temperature_scales_the_starting_noise():
    torch.manual_seed(0)
    afm = AffordanceFlow(AFMConfig(text_dim=8)).eval()
    pts, text, direction = torch.rand(1, 128, 3) * 0.1, torch.rand(1, 8), torch.zeros(1, 6)

    def draw(seed: int, temperature: float | None) -> torch.Tensor:
        return afm.sample(pts, text, direction, 3, torch.Generator().manual_seed(seed), temperature)

    assert torch.equal(draw(1, 0.0), draw(2, 0.0))  # no noise: the flow's mean path, whatever the seed
    assert not torch.equal(draw(1, 1.0), draw(2, 1.0))
    assert torch.equal(draw(1, None), draw(1, AFMConfig().temperature))  # the config's default
    with pytest.raises(ValueError, match="temperature"):
        draw(1, -0.5)


def test_gfm_temperature_scales_the_starting_noise_and_batches_share_one_encoding():
    from afforddex_core.grasp.gfm import GFMConfig

    torch.manual_seed(0)
    gfm = GraspFlow(GFMConfig(text_dim=8)).eval()
    pts, aff, text, direction = torch.rand(1, 128, 3) * 0.1, torch.rand(1, 128), torch.rand(1, 8), torch.zeros(1, 6)

    def draw(seed: int, temperature: float | None, net: GraspFlow = gfm) -> torch.Tensor:
        return net.sample(pts, aff, text, direction, 3, 2, torch.Generator().manual_seed(seed),
                          temperature=temperature)[0]

    assert torch.equal(draw(1, 0.0), draw(2, 0.0))  # no noise: every grasp the flow's path from zero
    assert torch.allclose(draw(1, 0.0)[0], draw(1, 0.0)[2])
    assert not torch.allclose(draw(1, 1.0), draw(1, 0.5))
    assert torch.equal(draw(1, None), draw(1, 1.0))  # the config's default: the training prior
    cooler = GraspFlow(GFMConfig(text_dim=8, temperature=0.5)).eval()
    cooler.load_state_dict(gfm.state_dict())
    assert torch.equal(draw(1, None, cooler), draw(1, 0.5))
    with pytest.raises(ValueError, match="temperature"):
        draw(1, -1.0)
    # batches from one encoding: the first is what one call draws with the same generator, the next new grasps
    gen = torch.Generator().manual_seed(3)
    encoded = gfm.context(pts, aff, text, direction)
    parts = [gfm.sample_in_context(encoded, 3, 2, gen)[0] for _ in range(2)]
    whole = gfm.sample(pts, aff, text, direction, 3, 2, torch.Generator().manual_seed(3))[0]
    assert torch.allclose(parts[0], whole) and not torch.allclose(parts[0], parts[1])


def test_afm_predict_averages_subsets_of_a_large_cloud():
    torch.manual_seed(0)
    afm = AffordanceFlow(AFMConfig(text_dim=8, subset_points=64, subsets=3)).eval()
    text, direction = torch.rand(2, 8), torch.zeros(2, 6)
    small = torch.rand(2, 64, 3) * 0.1  # at most subset_points: sampled directly
    assert torch.equal(afm.predict(small, text, direction, 2, torch.Generator().manual_seed(4)),
                       afm.sample(small, text, direction, 2, torch.Generator().manual_seed(4)))
    large = torch.rand(2, 300, 3) * 0.1
    a = afm.predict(large, text, direction, 2, torch.Generator().manual_seed(4))
    b = afm.predict(large, text, direction, 2, torch.Generator().manual_seed(4))
    assert a.shape == (2, 300) and torch.equal(a, b) and a.min() >= 0 and a.max() <= 1
    assert not torch.equal(a, afm.predict(large, text, direction, 2, torch.Generator().manual_seed(5)))


def test_the_nearest_subset_point_is_the_distance_matrix_argmin():
    from afforddex_core.affordance.subsets import nearest_subset_point

    gen = torch.Generator().manual_seed(0)
    clouds = torch.rand(3, 500, 3, generator=gen)
    subsets = clouds[:, torch.randperm(500, generator=gen)[:64]]
    got = nearest_subset_point(clouds, subsets)
    assert got.dtype == torch.int64 and got.shape == (3, 500)
    assert torch.equal(got, torch.cdist(clouds, subsets).argmin(dim=-1))
    assert torch.equal(torch.gather(subsets, 1, got[..., None].expand(-1, -1, 3)).isclose(clouds).all(-1).sum(-1),
                       torch.full((3,), 64))  # each subset point is its own nearest


def test_an_afm_with_normals_uses_them_and_refuses_a_cloud_without():
    torch.manual_seed(0)
    afm = AffordanceFlow(AFMConfig(text_dim=8, normals=True, subset_points=64, subsets=2))
    pts, text, direction = torch.rand(2, 96, 3) * 0.1, torch.randn(2, 8), torch.zeros(2, 6)
    normals = torch.nn.functional.normalize(torch.randn(2, 96, 3), dim=-1)
    loss = afm.loss(pts, torch.rand(2, 96), text, direction, normals=normals)
    assert torch.isfinite(loss)
    gen = torch.Generator().manual_seed(0)
    with_up = afm.predict(pts, text, direction, 2, gen, normals=normals)
    gen = torch.Generator().manual_seed(0)
    with_down = afm.predict(pts, text, direction, 2, gen, normals=-normals)
    assert with_up.shape == (2, 96) and not torch.equal(with_up, with_down)  # the normals reach the map
    with pytest.raises(ValueError, match="trained with normals"):
        afm.predict(pts, text, direction, 2)
