"""Grasp quality Q1 (the epsilon metric) as DexGraspNet defines it.

Contacts: per hand link, the hand surface sample nearest the object; the link touches when that sample
lies within `contact_distance` (1 cm) of the object surface, and the contact is then the nearest object
surface sample with its normal. Each contact spans a friction cone of `edges` (8) unit forces around the
inward normal with friction coefficient mu (1). Wrenches: [f, torque_scale * (p - centre) x f], torque
scale 10 (per metre), centre the object's centre. Q1 is the radius of the largest ball about the origin
inside the convex hull of the wrenches and the origin: 0 where the origin lies on the hull (no force
closure) and where the hull cannot be built (too few or degenerate contacts). A grasp whose max
penetration exceeds 5 mm counts as 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError, cKDTree

PENETRATION_LIMIT = 0.005  # m
_ON_HULL = 1e-9  # a facet this close to the origin passes through it (rounding)


@dataclass(frozen=True)
class Q1Config:
    mu: float = 1.0
    edges: int = 8
    torque_scale: float = 10.0  # 1/m: torques weigh as forces at 10 cm
    contact_distance: float = 0.01  # m


def _tangents(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors orthogonal to each other and to the unit normals (M, 3)."""
    helper = np.where(np.abs(normal[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    u = np.cross(normal, helper)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    return u, np.cross(normal, u)


def contact_wrenches(points: np.ndarray, normals: np.ndarray, centre: np.ndarray,
                     cfg: Q1Config = Q1Config()) -> np.ndarray:
    """(M * edges, 6) wrenches of the friction-cone edges at contacts `points` (M, 3) with outward object
    normals (M, 3); forces push into the object."""
    n = -np.asarray(normals, dtype=np.float64)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    u, v = _tangents(n)
    angle = 2.0 * np.pi * np.arange(cfg.edges) / cfg.edges
    forces = n[:, None] + cfg.mu * (np.cos(angle)[None, :, None] * u[:, None] + np.sin(angle)[None, :, None] * v[:, None])
    forces /= np.linalg.norm(forces, axis=-1, keepdims=True)
    arm = np.asarray(points, dtype=np.float64)[:, None] - np.asarray(centre, dtype=np.float64)
    torques = cfg.torque_scale * np.cross(arm, forces)
    return np.concatenate([forces, torques], axis=-1).reshape(-1, 6)


def q1_of_contacts(points: np.ndarray, normals: np.ndarray, centre: np.ndarray, cfg: Q1Config = Q1Config()) -> float:
    """Q1 of point contacts with friction (see the module text); 0 without force closure."""
    if len(points) == 0:
        return 0.0
    wrenches = np.vstack([contact_wrenches(points, normals, centre, cfg), np.zeros((1, 6))])
    try:
        hull = ConvexHull(wrenches)
    except (QhullError, ValueError):  # fewer than 7 points or all in a lower-dimensional subspace
        return 0.0
    # facets: normal . x + offset <= 0 inside, unit normals; the origin is one of the hull's points, so it
    # lies inside (all offsets < 0) or on the hull (an offset of 0)
    offsets = hull.equations[:, -1] / np.linalg.norm(hull.equations[:, :-1], axis=1)
    q1 = float(np.min(-offsets))
    return q1 if q1 > _ON_HULL else 0.0


def hand_contacts(hand_points: np.ndarray, hand_links: np.ndarray, object_points: np.ndarray,
                  object_normals: np.ndarray, cfg: Q1Config = Q1Config(),
                  tree: cKDTree | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(contact points (M, 3), outward normals (M, 3)): per hand link its surface sample nearest the
    object, kept within contact_distance, as the nearest object surface sample."""
    tree = tree or cKDTree(object_points)
    dist, nearest = tree.query(hand_points)
    points, normals = [], []
    for link in np.unique(hand_links):
        mine = np.flatnonzero(hand_links == link)
        best = mine[np.argmin(dist[mine])]
        if dist[best] <= cfg.contact_distance:
            points.append(object_points[nearest[best]])
            normals.append(object_normals[nearest[best]])
    if not points:
        return np.zeros((0, 3)), np.zeros((0, 3))
    return np.array(points), np.array(normals)


def grasp_q1(hand_points: np.ndarray, hand_links: np.ndarray, object_points: np.ndarray,
             object_normals: np.ndarray, centre: np.ndarray, penetration: np.ndarray,
             cfg: Q1Config = Q1Config()) -> np.ndarray:
    """(B,) Q1 of a batch of posed hands: hand surface samples (B, P, 3) with their link ids (P,), the
    object's surface samples (N, 3) and outward normals (N, 3) in the same frame, its centre (3,) and each
    grasp's max penetration (B,) in m (above 5 mm Q1 counts as 0)."""
    tree, links = cKDTree(object_points), np.asarray(hand_links)
    out = np.zeros(len(hand_points))
    for i, pts in enumerate(np.asarray(hand_points, dtype=np.float64)):
        if penetration[i] > PENETRATION_LIMIT:
            continue
        c, n = hand_contacts(pts, links, object_points, object_normals, cfg, tree)
        out[i] = q1_of_contacts(c, n, centre, cfg)
    return out
