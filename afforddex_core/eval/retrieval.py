"""Feature-space metrics on evaluator features: FID and R-precision (the paper's supplement B.1).

FID: the Frechet distance between Gaussians fitted to two feature sets,
     |mu_a - mu_b|^2 + tr(S_a + S_b - 2 (S_a S_b)^(1/2)).
R-precision: each grasp ranks a pool of guidances by cosine similarity of its feature to theirs; the
     pool holds its own guidance, `same_category` guidances of its category with another action and the
     rest from other categories (32 in all: 1 + 3 + 28); top-k is the fraction of grasps whose own guidance
     ranks among the first k.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy import linalg

POOL_SIZE = 32
SAME_CATEGORY = 3


def frechet_distance(a: np.ndarray, b: np.ndarray) -> float:
    """FID of feature sets a (N, D) and b (M, D), each with at least two rows."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.ndim != 2 or b.ndim != 2 or a.shape[1] != b.shape[1] or len(a) < 2 or len(b) < 2:
        raise ValueError(f"need two feature sets (N >= 2, D) of one width, got {a.shape} and {b.shape}")
    mu_a, mu_b = a.mean(0), b.mean(0)
    cov_a, cov_b = np.atleast_2d(np.cov(a, rowvar=False)), np.atleast_2d(np.cov(b, rowvar=False))
    root = linalg.sqrtm(cov_a @ cov_b)
    if not np.isfinite(root).all():  # singular products: regularise both a little
        eps = 1e-6 * np.eye(len(cov_a))
        root = linalg.sqrtm((cov_a + eps) @ (cov_b + eps))
    root = np.real(root)
    return max(0.0, float(np.sum((mu_a - mu_b) ** 2) + np.trace(cov_a + cov_b - 2.0 * root)))  # >= 0 but for rounding


def guidance_pools(categories: Sequence[str], actions: Sequence[str], rng: np.random.Generator,
                   size: int = POOL_SIZE, same_category: int = SAME_CATEGORY) -> np.ndarray:
    """(N, size) guidance indices per item, its own first: `same_category` of the same category with
    another action (fewer, topped up from other categories, where there are not so many), the rest from
    other categories."""
    cats, acts = np.asarray(categories), np.asarray(actions)
    n = len(cats)
    if len(acts) != n:
        raise ValueError(f"{n} categories but {len(acts)} actions")
    pools = np.empty((n, size), dtype=np.int64)
    for i in range(n):
        same = np.flatnonzero((cats == cats[i]) & (acts != acts[i]))
        other = np.flatnonzero(cats != cats[i])
        k = min(same_category, len(same))
        if k + len(other) < size - 1:
            raise ValueError(f"item {i}: only {k + len(other)} distractors for a pool of {size}")
        pools[i, 0] = i
        pools[i, 1:1 + k] = rng.choice(same, k, replace=False)
        pools[i, 1 + k:] = rng.choice(other, size - 1 - k, replace=False)
    return pools


def r_precision(grasp_features: np.ndarray, text_features: np.ndarray, pools: np.ndarray,
                ks: Sequence[int] = (1, 2, 3)) -> dict[int, float]:
    """Top-k R-precision: grasp i's own guidance is text row pools[i, 0]; pools (N, P) index text rows."""
    g = np.asarray(grasp_features, dtype=np.float64)
    t = np.asarray(text_features, dtype=np.float64)
    g = g / np.linalg.norm(g, axis=1, keepdims=True).clip(1e-12)
    t = t / np.linalg.norm(t, axis=1, keepdims=True).clip(1e-12)
    scores = np.einsum("nd,npd->np", g, t[pools])
    rank = (scores[:, 1:] > scores[:, :1]).sum(1)  # how many distractors beat the own guidance
    return {k: float(np.mean(rank < k)) for k in ks}
