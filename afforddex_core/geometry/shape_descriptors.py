"""Local shape descriptors of a cloud: how line-, plane- or volume-like each point's neighbourhood is.

For each radius, the covariance of a point's neighbours within it (of its `neighbours` nearest points, and at
least its `MIN_NEIGHBOURS` nearest whatever their distance) has eigenvalues l1 >= l2 >= l3; the point gets
linearity (l1 - l2) / l1, planarity (l2 - l3) / l1 and scattering l3 / l1 (they sum to one). A thin shaft is
line-like at a centimetre or two, a body's surface plane-like, a rim or a corner neither. They do not change
when the cloud is turned, moved or scaled with its radii.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial import cKDTree

DESCRIPTOR_RADII = (0.01, 0.02)  # m
DESCRIPTOR_NEIGHBOURS = 128
MIN_NEIGHBOURS = 4
DESCRIPTOR_FEATURES = 3 * len(DESCRIPTOR_RADII)  # per point, with the default radii


def shape_descriptors(points: np.ndarray, radii: Sequence[float] = DESCRIPTOR_RADII,
                      neighbours: int = DESCRIPTOR_NEIGHBOURS, workers: int = 1) -> np.ndarray:
    """(N, 3 len(radii)) float32: linearity, planarity and scattering of each point's neighbourhood at each radius
    (the module doc), for a cloud (N, 3). A neighbourhood whose points all coincide gets zeros."""
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"points must be (N, 3), got {points.shape}")
    if len(points) < 2:
        raise ValueError(f"need at least 2 points for shape descriptors, got {len(points)}")
    if not np.isfinite(points).all():
        raise ValueError("points must be finite")
    if not radii or min(radii) <= 0:
        raise ValueError(f"radii must be positive, got {radii}")
    k = min(neighbours, len(points))
    dist, index = cKDTree(points).query(points, k=k, workers=workers)
    near = points[index] - points[:, None]  # (N, k, 3), about each point (moments stay well scaled)
    out = [_eigen_features(near, (dist <= r) | (np.arange(k) < MIN_NEIGHBOURS)) for r in radii]
    return np.concatenate(out, axis=1).astype(np.float32)


def _eigen_features(near: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """(N, 3) linearity, planarity, scattering of the masked neighbours (N, k, 3)."""
    w = mask.astype(np.float64)[..., None]
    count = w.sum(axis=1)  # (N, 1)
    mean = (w * near).sum(axis=1) / count  # (N, 3)
    cov = np.matmul((w * near).transpose(0, 2, 1), near) / count[..., None] - mean[:, :, None] * mean[:, None, :]
    l3, l2, l1 = np.moveaxis(np.clip(np.linalg.eigvalsh(cov), 0.0, None), -1, 0)  # ascending
    safe = np.where(l1 > 1e-16, l1, 1.0)
    feats = np.stack([(l1 - l2) / safe, (l2 - l3) / safe, l3 / safe], axis=1)
    feats[l1 <= 1e-16] = 0.0
    return feats
