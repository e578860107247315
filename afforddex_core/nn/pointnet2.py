"""PointNet++ (Qi et al. 2017): set abstraction (single- or multi-scale grouping) and feature propagation.

PointNet2Segmenter gives per-point features of the input cloud; PointNet2Tokens gives a set of
downsampled tokens (centres and features) for attention.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import torch
from torch import nn

from afforddex_core.nn.point_ops import ball_query, farthest_point_sample, gather, three_nn_interpolate


def mlp(dims: Sequence[int], last_activation: bool = True, norm: bool = True) -> nn.Sequential:
    """Linear layers with (LayerNorm and) GELU between them; the grouped MLPs of set abstraction run on
    many more rows, so they take plain ReLU (norm=False), far cheaper on a CPU."""
    layers: list[nn.Module] = []
    for i, (a, b) in enumerate(zip(dims[:-1], dims[1:], strict=True)):
        layers.append(nn.Linear(a, b))
        if last_activation or i < len(dims) - 2:
            layers += [nn.LayerNorm(b), nn.GELU()] if norm else [nn.ReLU()]
    return nn.Sequential(*layers)


@dataclass(frozen=True)
class SAScale:
    radius: float
    samples: int  # points grouped per centre
    widths: tuple[int, ...]  # the shared MLP's output widths


class SetAbstraction(nn.Module):
    """Sample `centres` points by FPS, group neighbours at one or more radii, PointNet each group."""

    def __init__(self, centres: int, in_features: int, scales: Sequence[SAScale]) -> None:
        super().__init__()
        self.centres, self.scales = centres, tuple(scales)
        self.mlps = nn.ModuleList(mlp([in_features + 3, *s.widths], norm=False) for s in self.scales)
        self.out_features = sum(s.widths[-1] for s in self.scales)

    def forward(self, points: torch.Tensor, features: torch.Tensor | None) -> tuple[torch.Tensor, torch.Tensor]:
        count = min(self.centres, points.shape[1])
        centres = gather(points, farthest_point_sample(points, count))
        outs = []
        for scale, net in zip(self.scales, self.mlps, strict=True):
            idx = ball_query(points, centres, scale.radius, scale.samples)
            local = (gather(points, idx) - centres[:, :, None]) / scale.radius  # (B, S, K, 3), unit ball
            grouped = local if features is None else torch.cat([local, gather(features, idx)], dim=-1)
            outs.append(net(grouped).amax(dim=2))
        return centres, torch.cat(outs, dim=-1)


class FeaturePropagation(nn.Module):
    """Interpolate coarse features to finer points, concatenate the fine skip features, MLP."""

    def __init__(self, coarse: int, skip: int, widths: Sequence[int]) -> None:
        super().__init__()
        self.net = mlp([coarse + skip, *widths])
        self.out_features = widths[-1]

    def forward(self, fine: torch.Tensor, fine_features: torch.Tensor | None, coarse: torch.Tensor,
                coarse_features: torch.Tensor) -> torch.Tensor:
        up = three_nn_interpolate(fine, coarse, coarse_features)
        return self.net(up if fine_features is None else torch.cat([up, fine_features], dim=-1))


@dataclass(frozen=True)
class PointNet2Config:
    in_features: int = 0  # per-point features beyond xyz
    centres: tuple[int, ...] = (256, 64)
    scales: tuple[tuple[SAScale, ...], ...] = (
        (SAScale(0.02, 16, (32, 32, 64)), SAScale(0.05, 32, (32, 32, 64))),
        (SAScale(0.08, 32, (128, 128)),),
    )
    out_features: int = 128


class PointNet2Segmenter(nn.Module):
    """Per-point features (B, N, out) of a cloud (B, N, 3) with optional input features (B, N, C)."""

    def __init__(self, cfg: PointNet2Config = PointNet2Config()) -> None:
        super().__init__()
        if len(cfg.centres) != len(cfg.scales):
            raise ValueError("PointNet2Config: one scale list per set abstraction level")
        self.cfg = cfg
        self.down = nn.ModuleList()
        widths = [cfg.in_features]
        for centres, scales in zip(cfg.centres, cfg.scales, strict=True):
            sa = SetAbstraction(centres, widths[-1], scales)
            self.down.append(sa)
            widths.append(sa.out_features)
        self.up = nn.ModuleList()
        coarse = widths[-1]
        for skip in reversed(widths[:-1]):
            fp = FeaturePropagation(coarse, skip, (cfg.out_features, cfg.out_features))
            self.up.append(fp)
            coarse = fp.out_features
        self.out_features = cfg.out_features

    def forward(self, points: torch.Tensor, features: torch.Tensor | None = None) -> torch.Tensor:
        levels = [(points, features)]
        for sa in self.down:
            levels.append(sa(*levels[-1]))
        coarse_pts, coarse_feat = levels[-1]
        for fp, (fine_pts, fine_feat) in zip(self.up, reversed(levels[:-1]), strict=True):
            coarse_feat = fp(fine_pts, fine_feat, coarse_pts, coarse_feat)
            coarse_pts = fine_pts
        return coarse_feat


class PointNet2Tokens(nn.Module):
    """Downsampling encoder: (B, N, 3) [+ features] -> token centres (B, S, 3) and features (B, S, out)."""

    def __init__(self, cfg: PointNet2Config = PointNet2Config()) -> None:
        super().__init__()
        self.down = nn.ModuleList()
        width = cfg.in_features
        for centres, scales in zip(cfg.centres, cfg.scales, strict=True):
            sa = SetAbstraction(centres, width, scales)
            self.down.append(sa)
            width = sa.out_features
        self.head = nn.Linear(width + 3, cfg.out_features)
        self.out_features = cfg.out_features

    def forward(self, points: torch.Tensor, features: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        for sa in self.down:
            points, features = sa(points, features)
        return points, self.head(torch.cat([features, points], dim=-1))
