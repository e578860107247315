"""Affordance ground truth as in the paper: each grasp's contact map is the distance from every scene
point to the hand surface; a group's map is the minimum over its grasps; Gaussian smoothing over each
point's neighbours (sigma = the cloud's mean nearest-neighbour distance); then the distance is mapped to
a value in 0..1 by

    a = exp(-d / tau),  tau = 15 mm

(1 on the hand, 0.51 at 1 cm, 0.26 at 2 cm). tau is ours: the paper leaves the map open. It is the
scale of a finger pad: the affordance marks the region a group's hands reach, not only the few
millimetres their samples touched (with a handful of grasps per group, tau = 5 mm gave contact-map-like
slivers: 4 % of the points above 0.5, less predictable from the sentence than the part itself).
a >= 0.5 is the region within 1.04 cm of the group's hands."""

from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.spatial import cKDTree

TAU = 0.015  # m


def smoothing_matrix(points: np.ndarray) -> sparse.csr_matrix:
    """Row-normalised Gaussian weights over neighbours within 3 sigma, sigma = mean nearest-neighbour distance."""
    tree = cKDTree(points)
    nn, _ = tree.query(points, k=2)
    sigma = float(np.mean(nn[:, 1]))
    pairs = tree.sparse_distance_matrix(tree, 3 * sigma, output_type="coo_matrix")
    w = sparse.coo_matrix((np.exp(-pairs.data**2 / (2 * sigma**2)), (pairs.row, pairs.col)), shape=pairs.shape)
    w = (w + sparse.identity(len(points))).tocsr()  # each point with itself (distance 0 is not stored)
    return sparse.diags(1.0 / np.asarray(w.sum(axis=1)).ravel()) @ w


def hand_distances(points: np.ndarray, hand_surfaces: np.ndarray) -> np.ndarray:
    """(G, N): distance from each scene point to each grasp's hand surface samples (G, P, 3)."""
    return np.stack([cKDTree(h).query(points)[0] for h in hand_surfaces]).astype(np.float32)


def to_value(distance: np.ndarray) -> np.ndarray:
    return np.exp(-np.asarray(distance) / TAU).astype(np.float32)


def contact_maps(distances: np.ndarray, smooth: sparse.csr_matrix) -> np.ndarray:
    """Per-grasp maps (G, N) in 0..1 from raw distances (G, N)."""
    return to_value((smooth @ distances.T).T)


def group_affordance(distances: np.ndarray, members: list[np.ndarray], smooth: sparse.csr_matrix) -> np.ndarray:
    """(groups, N): min over each group's grasps (rows of `distances`), smoothed, mapped to 0..1."""
    union = np.stack([distances[m].min(axis=0) for m in members])
    return to_value((smooth @ union.T).T)
