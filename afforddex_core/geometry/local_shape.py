"""Local shape of a cloud at each point: how line-like, plane-like or round its neighbourhood is.

From the eigenvalues l1 >= l2 >= l3 of the covariance of the points within a radius: linearity
(l1 - l2) / l1, planarity (l2 - l3) / l1 and scattering l3 / l1 (each in [0, 1], summing to 1), at a
fine and a coarse radius. A thin rod (a screwdriver's shaft, a glass's stem) is line-like at the coarse
radius where a bulky part is not; the features come from the whole cloud, finer than the AFM's
PointNet++ sees on its 1024-point subsets.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

SHAPE_RADII = (0.01, 0.025)  # m
# the coarse radius looks among every 8th point only (a dataset cloud has 1-2 mm spacing): the nearest
# SHAPE_NEIGHBOURS of them then reach it
SHAPE_STRIDES = (1, 8)
SHAPE_NEIGHBOURS = 64  # at most this many nearest points within each radius
SHAPE_FEATURES = 3 * len(SHAPE_RADII)


def local_shape(points: np.ndarray, radii: tuple[float, ...] = SHAPE_RADII,
                strides: tuple[int, ...] = SHAPE_STRIDES, neighbours: int = SHAPE_NEIGHBOURS) -> np.ndarray:
    """(N, 3 len(radii)) float32: linearity, planarity, scattering per radius (see the module doc), among
    every strides[i]-th point for radius i. A point with fewer than three neighbours within a radius gets
    (0, 0, 1) there."""
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"points must be (N, 3), got {points.shape}")
    n = len(points)
    if n == 0:
        return np.zeros((0, 3 * len(radii)), dtype=np.float32)
    if len(strides) != len(radii):
        raise ValueError("one stride per radius")
    out = []
    for r, stride in zip(radii, strides, strict=True):
        pool = points[::stride]
        k = min(neighbours, len(pool))
        dist, idx = cKDTree(pool).query(points, k=k)
        near = pool[idx.reshape(n, k)]
        inside = dist.reshape(n, k) <= r
        count = inside.sum(axis=1)
        mean = (near * inside[..., None]).sum(axis=1) / np.maximum(count, 1)[:, None]
        centred = (near - mean[:, None]) * inside[..., None]
        cov = np.einsum("nki,nkj->nij", centred, centred) / np.maximum(count, 1)[:, None, None]
        ev = np.clip(np.linalg.eigvalsh(cov)[:, ::-1], 0.0, None)  # l1 >= l2 >= l3
        l1 = np.maximum(ev[:, 0], 1e-12)
        feats = np.stack([(ev[:, 0] - ev[:, 1]) / l1, (ev[:, 1] - ev[:, 2]) / l1, ev[:, 2] / l1], axis=1)
        feats[count < 3] = (0.0, 0.0, 1.0)
        out.append(feats)
    return np.concatenate(out, axis=1).astype(np.float32)
