"""The contrastive grasp-guidance evaluator (AffordDexGrasp supplement B.1): the feature space in which
FID and R-precision are measured.

A PointNet++ encodes the hand-object cloud (object points and the posed hand's surface samples, a flag
telling them apart, centred on the object cloud); an MLP maps the guidance's sentence feature to the same
space; both are unit vectors. Training is InfoNCE over a batch in both directions, with every pair that
matches counting as a positive: a match is the same object category and the same grasp group (part and
approach direction). In our data a group's grasps serve all of its intentions, so the group, not the
intention word, is what a grasp can show.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import torch
import torch.nn.functional as F
from torch import nn

from afforddex_core.hand.model import HandModel, HandPose
from afforddex_core.nn.cloud_frame import cloud_origin
from afforddex_core.nn.pointnet2 import PointNet2Config, PointNet2Tokens, SAScale


def _evaluator_pointnet() -> PointNet2Config:
    return PointNet2Config(in_features=1, centres=(128, 32),
                           scales=((SAScale(0.03, 16, (32, 32, 64)), SAScale(0.06, 24, (32, 32, 64))),
                                   (SAScale(0.1, 32, (128, 128)),)),
                           out_features=128)


@dataclass(frozen=True)
class EvaluatorConfig:
    dim: int = 128
    text_dim: int = 384
    object_points: int = 512
    hand_points: int = 256  # taken evenly from the hand model's `hand_surface_points` surface samples
    hand_surface_points: int = 1024
    temperature: float = 0.07  # the starting InfoNCE temperature (learned from there)
    pointnet: PointNet2Config = field(default_factory=_evaluator_pointnet)

    def to_dict(self) -> dict:
        return asdict(self)


def hand_object_cloud(hand: HandModel, pose: HandPose, object_points: torch.Tensor,
                      hand_points: int) -> tuple[torch.Tensor, torch.Tensor]:
    """(points (B, No + hand_points, 3), hand flag (B, No + hand_points)) of posed hands and their object
    clouds (B, No, 3), centred on each object cloud's origin."""
    surface, _, _ = hand.surface_points(pose)
    idx = torch.linspace(0, surface.shape[1] - 1, hand_points, device=surface.device).round().long()
    h = surface[:, idx].to(object_points.dtype)
    points = torch.cat([object_points, h], dim=1)
    flag = torch.cat([torch.zeros(object_points.shape[:2]), torch.ones(h.shape[:2])], dim=1).to(points)
    return points - cloud_origin(object_points)[:, None], flag


def info_nce(grasp: torch.Tensor, text: torch.Tensor, match: torch.Tensor, scale: torch.Tensor) -> torch.Tensor:
    """Symmetric InfoNCE with several positives: unit features (B, D) each, match (B, B) bool with a true
    diagonal, logit scale (the inverse temperature)."""
    logits = scale * grasp @ text.T
    positive = torch.where(match, logits, torch.full_like(logits, float("-inf")))
    g2t = torch.logsumexp(logits, 1) - torch.logsumexp(positive, 1)
    t2g = torch.logsumexp(logits, 0) - torch.logsumexp(positive, 0)
    return 0.5 * (g2t.mean() + t2g.mean())


class GraspEvaluator(nn.Module):
    def __init__(self, cfg: EvaluatorConfig = EvaluatorConfig()) -> None:
        super().__init__()
        self.cfg = cfg
        self.tokens = PointNet2Tokens(cfg.pointnet)
        self.grasp_head = nn.Sequential(nn.Linear(cfg.pointnet.out_features, cfg.dim), nn.GELU(),
                                        nn.Linear(cfg.dim, cfg.dim))
        self.text_head = nn.Sequential(nn.Linear(cfg.text_dim, cfg.dim), nn.GELU(), nn.Linear(cfg.dim, cfg.dim))
        self.log_scale = nn.Parameter(torch.tensor(1.0 / cfg.temperature).log())

    def grasp_features(self, points: torch.Tensor, hand_flag: torch.Tensor) -> torch.Tensor:
        """(B, dim) unit features of centred hand-object clouds (B, N, 3) with their hand flags (B, N)."""
        _, tokens = self.tokens(points, hand_flag[..., None])
        return F.normalize(self.grasp_head(tokens.amax(dim=1)), dim=-1)

    def text_features(self, sentence_features: torch.Tensor) -> torch.Tensor:
        """(B, dim) unit features of sentence-encoder features (B, text_dim)."""
        return F.normalize(self.text_head(sentence_features), dim=-1)

    def loss(self, points: torch.Tensor, hand_flag: torch.Tensor, sentence_features: torch.Tensor,
             match: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(InfoNCE loss, (B,) whether each grasp's best-scoring sentence in the batch matches it)."""
        g, t = self.grasp_features(points, hand_flag), self.text_features(sentence_features)
        scale = self.log_scale.exp().clamp(max=100.0)
        hit = match.gather(1, (g @ t.T).argmax(dim=1, keepdim=True)).squeeze(1)
        return info_nce(g, t, match, scale), hit
