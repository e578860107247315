"""FID and R-precision on features with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from afforddex_core.eval.retrieval import frechet_distance, guidance_pools, r_precision


def test_fid_is_zero_for_one_set_and_matches_the_gaussian_formula():
    rng = np.random.default_rng(0)
    a = rng.normal(size=(4000, 3))
    assert frechet_distance(a, a) == pytest.approx(0.0, abs=1e-6)
    # N(0, 1) against N(2, 4) per dimension: 4 + (1 + 4 - 2 * 2) = 5 per dimension
    b = 2.0 + 2.0 * rng.normal(size=(4000, 3))
    assert frechet_distance(a, b) == pytest.approx(15.0, rel=0.05)
    with pytest.raises(ValueError, match="feature sets"):
        frechet_distance(a[:1], b)


def _items(n_cat: int = 10, actions: tuple[str, ...] = ("use", "hold", "lift", "hand over")):
    cats = [f"c{i}" for i in range(n_cat) for _ in actions]
    acts = [a for _ in range(n_cat) for a in actions]
    return cats, acts


def test_pools_hold_the_own_guidance_three_same_category_and_the_rest_from_others():
    cats, acts = _items()
    pools = guidance_pools(cats, acts, np.random.default_rng(0))
    assert pools.shape == (40, 32)
    for i, pool in enumerate(pools):
        assert pool[0] == i and len(set(pool)) == 32
        same = [j for j in pool[1:] if cats[j] == cats[i]]
        assert len(same) == 3 and all(acts[j] != acts[i] for j in same)
    with pytest.raises(ValueError, match="distractors"):
        guidance_pools(cats[:8], acts[:8], np.random.default_rng(0))


def test_r_precision_is_one_for_matching_features_and_chance_for_random_ones():
    cats, acts = _items()
    rng = np.random.default_rng(1)
    pools = guidance_pools(cats, acts, rng)
    text = rng.normal(size=(40, 16))
    top = r_precision(text + 0.01 * rng.normal(size=text.shape), text, pools)
    assert top == {1: 1.0, 2: 1.0, 3: 1.0}
    chance = [r_precision(rng.normal(size=(40, 16)), text, pools)[3] for _ in range(50)]
    assert np.mean(chance) == pytest.approx(3 / 32, abs=0.03)
