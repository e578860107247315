"""Test-time turns of the AFM's random subsets (subsets.py) about the vertical through the cloud's origin.

The PointNet++ features are not invariant to a turn of the cloud about z; seeing each subset turned by its
own small angle (spread evenly over [-r, r]) and averaging the maps votes over nearby views. The map is
per point, so it needs no turning back. The directions (front, left, ...) stay meaningful for small angles.
"""

from __future__ import annotations

import math

import torch

from afforddex_core.nn.cloud_frame import cloud_origin


def turn_angles(subsets: int, spread_deg: float) -> torch.Tensor:
    """(subsets,) angles in radians spread evenly over [-spread, spread] (one subset: no turn)."""
    if subsets <= 1:
        return torch.zeros(max(subsets, 0))
    return torch.linspace(-spread_deg, spread_deg, subsets) * (math.pi / 180.0)


def turn_about_z(points: torch.Tensor, pivots: torch.Tensor, angles: torch.Tensor) -> torch.Tensor:
    """Clouds (R, M, 3) turned about the vertical through `pivots` (R, 3) by `angles` (R,) radians."""
    c, s = torch.cos(angles).to(points)[:, None], torch.sin(angles).to(points)[:, None]
    rel = points - pivots[:, None]
    x, y = rel[..., 0], rel[..., 1]
    turned = torch.stack([c * x - s * y, s * x + c * y, rel[..., 2]], dim=-1)
    return turned + pivots[:, None]


def turn_subsets(subs: torch.Tensor, normals: torch.Tensor | None, clouds: torch.Tensor, per_cloud: int,
                 spread_deg: float) -> tuple[torch.Tensor, torch.Tensor | None]:
    """Subsets (B k, M, 3) of clouds (B, N, 3), k = `per_cloud` a cloud, each turned about its cloud's origin
    by its angle (turn_angles); their normals (B k, M, 3) turned alike (None stays None)."""
    angles = turn_angles(per_cloud, spread_deg).to(subs.device).repeat(clouds.shape[0])  # row i k + j: angle j
    pivots = cloud_origin(clouds).repeat_interleave(per_cloud, dim=0)
    turned = turn_about_z(subs, pivots, angles)
    if normals is None:
        return turned, None
    return turned, turn_about_z(normals, torch.zeros_like(pivots), angles)
