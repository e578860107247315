"""Geometric grasp metrics on known objects.

max penetration  depth (m) of the deepest of the object's surface samples (4096) inside the hand
hand chamfer     (mean nearest distance a->b + mean b->a) / 2 between two grasps' hand surface samples (m)
"""

from __future__ import annotations

import torch

from afforddex_core.hand.model import HandModel, HandPose


def max_penetration(hand: HandModel, pose: HandPose, object_points: torch.Tensor) -> torch.Tensor:
    """(B,) max depth of object points (N, 3) inside each hand of the batch."""
    return torch.relu(-hand.signed_distance(pose, object_points.to(hand.dtype))).amax(-1)


def hand_chamfer(hand: HandModel, a: HandPose, b: HandPose) -> torch.Tensor:
    """(B,) symmetric mean nearest-point distance between the hands of two batches."""
    pa, pb = hand.surface_points(a)[0], hand.surface_points(b)[0]
    d = torch.cdist(pa, pb)
    return 0.5 * (d.min(dim=2).values.mean(-1) + d.min(dim=1).values.mean(-1))
