"""Part affinity: an auxiliary AFM training loss that makes the per-point scene features group points by part.

Why: on Open Set A's unseen categories the part mask alone scores a Point IoU of 0.59 on the parts whose names
the AFM never read, where the AFM scores 0.42; its maps do not follow a new shape's part boundaries. Which
points belong together is a question of geometry that carries over to new categories (where a thin shaft meets
a thick handle), unlike the parts' names. So the PointNet++ features, through a small linear head, are pulled
together for points of one part and apart for points of different parts (a supervised contrastive loss over a
random subset of each cloud's points); off the object, the shelf and the table are one label each. Training
only: inference never uses the head.
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F


def point_part_labels(part_label: np.ndarray, object_label: np.ndarray) -> np.ndarray:
    """(N,) int64 labels of a scene's points: the part index on the object, else -1 - object_label (-2 shelf,
    -3 table), so that each support is a group of its own."""
    part = np.asarray(part_label, dtype=np.int64)
    return np.where(part >= 0, part, -1 - np.asarray(object_label, dtype=np.int64))


def part_affinity_loss(embedding: torch.Tensor, labels: torch.Tensor, anchors: int = 256,
                       temperature: float = 0.1, generator: torch.Generator | None = None) -> torch.Tensor:
    """Supervised contrastive loss of per-point embeddings (B, N, D) with labels (B, N): each of `anchors` random
    points per cloud is pulled towards the others of its label, against all others of the subset. Anchors
    without another point of their label do not count; 0 when no anchor does."""
    if embedding.shape[:2] != labels.shape:
        raise ValueError(f"embedding {tuple(embedding.shape)} and labels {tuple(labels.shape)} disagree")
    b, n = labels.shape
    m = min(anchors, n)
    pick = torch.argsort(torch.rand(b, n, generator=generator, device=labels.device), dim=1)[:, :m]
    e = F.normalize(torch.gather(embedding, 1, pick[..., None].expand(-1, -1, embedding.shape[-1])), dim=-1)
    lab = torch.gather(labels, 1, pick)
    logits = e @ e.transpose(1, 2) / temperature
    self_pair = torch.eye(m, dtype=torch.bool, device=labels.device)[None]
    logits = logits.masked_fill(self_pair, float("-inf"))
    log_prob = logits - torch.logsumexp(logits, dim=-1, keepdim=True)
    positive = (lab[:, :, None] == lab[:, None, :]) & ~self_pair
    count = positive.sum(-1)
    per_anchor = -(log_prob.masked_fill(~positive, 0.0)).sum(-1) / count.clamp(min=1)
    valid = count > 0
    if not bool(valid.any()):
        return embedding.sum() * 0.0
    return per_anchor[valid].mean()
