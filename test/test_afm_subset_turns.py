"""Test-time turns of the AFM's subsets: the angles, the turn itself, and what the flows see and give back."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest
import torch

from afforddex_core.affordance.afm import AFMConfig
from afforddex_core.affordance.subset_turns import turn_about_z, turn_angles, turn_subsets
from afforddex_core.affordance.subsets import predict_on_subsets


def test_the_angles_spread_evenly_over_the_range():
    assert torch.allclose(turn_angles(4, 30.0) * 180.0 / math.pi, torch.tensor([-30.0, -10.0, 10.0, 30.0]))
    assert torch.equal(turn_angles(1, 30.0), torch.zeros(1))


def test_a_quarter_turn_about_a_pivot():
    pivot = torch.tensor([[1.0, 1.0, 0.0]])
    out = turn_about_z(torch.tensor([[[2.0, 1.0, 0.3]]]), pivot, torch.tensor([math.pi / 2]))
    assert torch.allclose(out, torch.tensor([[[1.0, 2.0, 0.3]]]), atol=1e-6)


def test_subsets_and_normals_turn_alike_about_their_clouds_origin():
    gen = torch.Generator().manual_seed(0)
    clouds = torch.rand(2, 50, 3, generator=gen)
    subs = clouds.repeat_interleave(4, dim=0)[:, :20]
    normals = torch.nn.functional.normalize(torch.randn(subs.shape, generator=gen), dim=-1)
    turned, turned_normals = turn_subsets(subs, normals, clouds, 4, 30.0)
    assert torch.allclose(turned[..., 2], subs[..., 2]) and torch.allclose(turned_normals.norm(dim=-1), torch.ones(8, 20))
    # the point-normal angle is kept, and rows 0 and 3 of each cloud turn the opposite ways
    assert torch.allclose((turned[:, 1] - turned[:, 0]).mul(turned_normals[:, 0]).sum(-1),
                          (subs[:, 1] - subs[:, 0]).mul(normals[:, 0]).sum(-1), atol=1e-5)
    assert not torch.allclose(turned[0], turned[3])


class _Reads:
    """A stand-in flow whose map is one coordinate of each point it is shown."""

    def __init__(self, axis: int, turn: float) -> None:
        self.axis = axis
        self.cfg = AFMConfig(subset_points=64, subsets=4, subset_turn_deg=turn)

    def sample(self, points, text, direction, steps, generator, temperature, normals):
        return points[..., self.axis]


@pytest.mark.parametrize("turn", [15.0, 30.0])
def test_maps_come_back_to_the_unturned_points(turn):
    points = torch.rand(1, 300, 3, generator=torch.Generator().manual_seed(1))
    text, direction = torch.zeros(1, 8), torch.eye(6)[None, 0]

    def run(axis: int, spread: float) -> torch.Tensor:
        return predict_on_subsets([_Reads(axis, spread)], points, text, direction,
                                  generator=torch.Generator().manual_seed(2), calibrated=False)

    assert torch.allclose(run(2, turn), run(2, 0.0), atol=1e-6)  # height is not turned, and maps go back alike
    assert not torch.allclose(run(0, turn), run(0, 0.0), atol=1e-3)  # the flows saw turned subsets
