"""Which points of a scene cloud are the support (a shelf, the table), not the object: a per-point segmenter.

The dataset's long tools lie on a cylindrical base, pens and toothbrushes stand in a holder, headphones on a
stand (data/builder supports), and those shelves are in the cloud the AFM reads. An affordance is a place on
the object; an AFM file that carries a segmenter (`afforddex calibrate-afm --support`) sets its map to 0 where
the segmenter sees support (subsets.predict_on_subsets). The network is a PointNet++ like the AFM's on the
cloud in the networks' cloud frame, each point's normal and place as its point features, and a linear head
giving each point's support logit; it is trained by binary cross-entropy on the scenes' object labels
(`afforddex train support`). Clouds larger than the training subsets are seen as random subsets of that size,
as the AFM sees them (subsets.py), each point's probability averaged over them; the subsets come from the
segmenter's own generator, so a caller's random stream is untouched.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import torch
from torch import nn

from afforddex_core.affordance.subsets import random_subsets, spread_mean
from afforddex_core.geometry.normals import batch_outward_normals
from afforddex_core.nn.cloud_frame import cloud_origin
from afforddex_core.nn.pointnet2 import PointNet2Config, PointNet2Segmenter

SUBSET_SEED = 0  # the segmenter's subsets are the same for the same cloud, whatever the caller draws


@dataclass(frozen=True)
class SupportConfig:
    subset_points: int = 1024
    subsets: int = 4
    threshold: float = 0.5  # support probability above which an AFM's map is set to 0 (subsets.py)
    # point features: the normals and the point's place in the cloud frame (PointNet++ sees only offsets
    # otherwise, and a shelf is told from an object mostly by where it lies: under and around it)
    pointnet: PointNet2Config = field(default_factory=lambda: PointNet2Config(in_features=6))

    def to_dict(self) -> dict:
        return asdict(self)


class SupportSegmenter(nn.Module):
    def __init__(self, cfg: SupportConfig = SupportConfig()) -> None:
        super().__init__()
        self.cfg = cfg
        self.scene = PointNet2Segmenter(cfg.pointnet)
        self.head = nn.Linear(self.scene.out_features, 1)

    def logits(self, points: torch.Tensor, normals: torch.Tensor) -> torch.Tensor:
        """(B, N) support logits of clouds (B, N, 3) with unit normals (B, N, 3), in the world frame."""
        local = points - cloud_origin(points)[:, None]
        return self.head(self.scene(local, torch.cat([normals, local], dim=-1))).squeeze(-1)

    def loss(self, points: torch.Tensor, normals: torch.Tensor, support: torch.Tensor) -> torch.Tensor:
        """Binary cross-entropy against (B, N) labels, 1 on the support."""
        return nn.functional.binary_cross_entropy_with_logits(self.logits(points, normals), support)

    @torch.no_grad()
    def probability(self, points: torch.Tensor, normals: torch.Tensor | None = None) -> torch.Tensor:
        """(B, N) support probability of clouds (B, N, 3) of any size; normals estimated from each cloud when
        not given (as the AFM's)."""
        if normals is None:
            normals = batch_outward_normals(points).to(points.dtype)
        n, m, k = points.shape[1], self.cfg.subset_points, self.cfg.subsets
        if n <= m or k < 1:
            return torch.sigmoid(self.logits(points, normals))
        generator = torch.Generator(device=points.device).manual_seed(SUBSET_SEED)
        clouds, subs, sub_normals = random_subsets(points, normals, m, k, generator)
        return spread_mean(torch.sigmoid(self.logits(subs, sub_normals)), clouds, subs, k)

    def words(self) -> str:
        return f"0 where its support segmenter sees shelf or table (probability above {self.cfg.threshold:g})"

    @torch.no_grad()
    def support_mask(self, points: torch.Tensor, normals: torch.Tensor | None = None) -> torch.Tensor:
        """(B, N) True where a point is seen as support; all False for a cloud it would take whole (no object
        left to grasp is no better a map than an ungated one). Point features after the normals are not read."""
        mask = self.probability(points, None if normals is None else normals[..., :3]) > self.cfg.threshold
        return mask & ~mask.all(dim=1, keepdim=True)

