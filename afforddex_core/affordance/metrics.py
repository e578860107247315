"""Affordance map metrics. Point IoU: |pred >= th and gt >= th| / |pred >= th or gt >= th| per map,
threshold 0.5 on both by default (a map whose union is empty scores 1)."""

from __future__ import annotations

import torch

IOU_THRESHOLD = 0.5


def point_iou(pred: torch.Tensor, gt: torch.Tensor, threshold: float = IOU_THRESHOLD) -> torch.Tensor:
    """(B,) Point IoU of maps (B, N)."""
    if pred.shape != gt.shape:
        raise ValueError(f"prediction {tuple(pred.shape)} and ground truth {tuple(gt.shape)} differ")
    p, g = pred >= threshold, gt >= threshold
    inter, union = (p & g).sum(-1).float(), (p | g).sum(-1).float()
    return torch.where(union > 0, inter / union.clamp_min(1), torch.ones_like(union))
