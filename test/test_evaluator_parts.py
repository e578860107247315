"""The evaluator's parts without training: the category batches and the contrastive loss."""

from __future__ import annotations

import math

import pytest
import torch

from afforddex_core.eval.evaluator import info_nce
from afforddex_core.training.samplers import CategoryBatchSampler


def test_batches_take_an_equal_share_of_eight_categories_and_each_item_at_most_once():
    cats = [f"c{i % 10}" for i in range(400)]
    sampler = CategoryBatchSampler(cats, batch=64, categories=8, seed=0)
    batches = list(sampler)
    assert len(batches) == len(sampler) >= 5
    seen = [i for b in batches for i in b]
    assert len(seen) == len(set(seen))
    for b in batches:
        counts = {}
        for i in b:
            counts[cats[i]] = counts.get(cats[i], 0) + 1
        assert sorted(counts.values()) == [8] * 8
    sampler.set_epoch(1)
    assert list(sampler) != batches  # a new order each epoch
    with pytest.raises(ValueError, match="fewer than 8"):
        CategoryBatchSampler(cats[:5], batch=64, categories=8)


def test_info_nce_counts_every_match_as_a_positive():
    g = torch.nn.functional.normalize(torch.randn(6, 8), dim=-1)
    match = torch.eye(6, dtype=torch.bool)
    perfect = info_nce(g, g, match, torch.tensor(50.0))
    assert perfect < 0.05
    # two grasps of one group with one sentence twice: alike, so with only the diagonal as positive the loss
    # is log 2 for both; with both matches counted it stays low
    g[1] = g[0]
    assert abs(info_nce(g, g, match, torch.tensor(50.0)) - 2 * math.log(2) / 6) < 0.01
    match[0, 1] = match[1, 0] = True
    assert info_nce(g, g, match, torch.tensor(50.0)) < 0.05
    # unrelated features: about log(batch)
    rand = torch.nn.functional.normalize(torch.randn(6, 8), dim=-1)
    assert abs(info_nce(g, rand, torch.eye(6, dtype=torch.bool), torch.tensor(1e-3)) - math.log(6)) < 0.01
