"""The part-affinity loss: low for features grouped by part, high for mixed ones, its gradient pulls parts apart;
the labels of scene points; an AFM trained with it on real scenes."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from afforddex_core.affordance.afm import AffordanceFlow, AFMConfig
from afforddex_core.affordance.part_affinity import part_affinity_loss, point_part_labels


def _labels(b: int = 2, n: int = 300) -> torch.Tensor:
    return torch.arange(n).repeat(b, 1) % 3


def test_grouped_features_score_lower_than_mixed_ones():
    labels = _labels()
    grouped = torch.nn.functional.one_hot(labels, 8).float() + 0.01 * torch.randn(2, 300, 8)
    mixed = torch.randn(2, 300, 8)
    g = torch.Generator().manual_seed(0)
    low = float(part_affinity_loss(grouped, labels, generator=g))
    high = float(part_affinity_loss(mixed, labels, generator=g))
    assert low < 0.5 * high, (low, high)


def test_its_gradient_separates_two_parts():
    labels = _labels()
    features = torch.randn(2, 300, 4, requires_grad=True)
    opt = torch.optim.Adam([features], lr=0.05)
    g = torch.Generator().manual_seed(1)
    first = float(part_affinity_loss(features, labels, generator=g))
    for _ in range(60):
        opt.zero_grad()
        part_affinity_loss(features, labels, generator=g).backward()
        opt.step()
    assert float(part_affinity_loss(features, labels, generator=g)) < 0.7 * first


def test_anchors_without_a_partner_do_not_count_and_shapes_are_checked():
    labels = torch.arange(10)[None]  # every point its own part: no positive pair
    assert float(part_affinity_loss(torch.randn(1, 10, 4), labels)) == 0.0
    with pytest.raises(ValueError, match="disagree"):
        part_affinity_loss(torch.randn(1, 10, 4), torch.zeros(1, 9, dtype=torch.long))


def test_support_points_get_one_label_each():
    labels = point_part_labels(np.array([0, 1, -1, -1, 2]), np.array([0, 0, 1, 2, 0]))
    assert labels.tolist() == [0, 1, -2, -3, 2] and labels.dtype == np.int64


def test_an_afm_without_the_head_refuses_part_labels_and_one_with_it_reports_the_term():
    points, normals = torch.rand(2, 256, 3), torch.nn.functional.normalize(torch.randn(2, 256, 3), dim=-1)
    args = (points, torch.rand(2, 256), torch.randn(2, 384), torch.eye(6)[:2], None, normals, _labels(2, 256))
    with pytest.raises(ValueError, match="no part-affinity head"):
        AffordanceFlow(AFMConfig(normals=True)).loss_terms(*args)
    terms = AffordanceFlow(AFMConfig(normals=True, affinity_dim=16)).loss_terms(*args)
    assert set(terms) == {"flow", "part_affinity"} and all(torch.isfinite(v) for v in terms.values())
