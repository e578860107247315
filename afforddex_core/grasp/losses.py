"""GFM training losses on the one-step estimate of the clean grasp (AffordDexGrasp supplement B).

pose     mean squared error of the grasp vector (grasp/encoding.py)
chamfer  symmetric chamfer of hand surface samples, squared distances in units of 10 cm
tip      mean squared fingertip distance, in units of 10 cm
Weights 10 / 1 / 2 as in the paper; no penetration loss (the optimisation handles penetration).
pen      (the ablation only) sum of the depths of cloud points inside the hand, in units of 10 cm
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from afforddex_core.grasp.encoding import TRANSLATION_SCALE, GraspCoder
from afforddex_core.hand.model import HandModel


@dataclass(frozen=True)
class GFMLossWeights:
    pose: float = 10.0
    chamfer: float = 1.0
    tip: float = 2.0


def chamfer(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """(B,) symmetric chamfer of point sets (B, P, 3) and (B, Q, 3): mean squared nearest distances."""
    d = torch.cdist(a, b) ** 2
    return d.min(dim=2).values.mean(-1) + d.min(dim=1).values.mean(-1)


def gfm_losses(hand: HandModel, coder: GraspCoder, estimate: torch.Tensor, target: torch.Tensor,
               origin: torch.Tensor, w: GFMLossWeights = GFMLossWeights()) -> dict[str, torch.Tensor]:
    """estimate and target: (B, dim) grasp vectors; origin (B, 3). Returns the terms and 'total' (scalars)."""
    pose = ((estimate - target) ** 2).mean()
    zero = torch.zeros_like(origin)  # shapes compare in the cloud frame: the origin cancels
    est = hand.forward(*coder.decode(estimate, zero))
    tgt = hand.forward(*coder.decode(target, zero))
    s = 1.0 / TRANSLATION_SCALE
    cham = chamfer(hand.surface_points(est)[0] * s, hand.surface_points(tgt)[0] * s).mean()
    tip = (((hand.fingertips(est) - hand.fingertips(tgt)) * s) ** 2).sum(-1).mean()
    terms = {"pose": pose, "chamfer": cham, "tip": tip}
    terms["total"] = w.pose * pose + w.chamfer * cham + w.tip * tip
    return terms


def penetration_loss(hand: HandModel, coder: GraspCoder, estimate: torch.Tensor, origin: torch.Tensor,
                     points: torch.Tensor) -> torch.Tensor:
    """Mean over the batch of the summed depth (units of 10 cm) of cloud points (B, N, 3) inside the hand
    that the grasp vectors (B, dim) place (exact primitive distances within 2 cm of a shape)."""
    pose = hand.forward(*coder.decode(estimate, origin))
    depth = torch.relu(-hand.signed_distance(pose, points))
    return (depth / TRANSLATION_SCALE).sum(-1).mean()
