"""Calibration of AFM maps: optional smoothing over each point's nearest neighbours, then a monotone
piecewise-linear map in [0, 1] that sends a chosen raw level to 0.5.

The averaged subset maps (subsets.py) are smoother and less confident than one flow sample, so the level
that best separates affordance from the rest need not be 0.5. Both settings are chosen on categories the
AFM never trained on (`afforddex tune-afm`, eval/afm_tuning.py) and stored in the AFM's config, so every
user of the map (the planner, GFM, the optimisation, the Point IoU at 0.5) reads the calibrated map.
The defaults (level 0.5, no smoothing) leave the map unchanged, bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from scipy.spatial import cKDTree


@dataclass(frozen=True)
class MapCalibration:
    level: float = 0.5  # the raw value that becomes 0.5
    neighbours: int = 0  # smoothing: each point's value the mean over its k nearest points (0 or 1: none)

    def __post_init__(self) -> None:
        if not 0.0 < self.level < 1.0:
            raise ValueError(f"calibration level must lie in (0, 1), got {self.level}")
        if self.neighbours < 0:
            raise ValueError(f"smoothing neighbours must be >= 0, got {self.neighbours}")

    @property
    def identity(self) -> bool:
        return self.level == 0.5 and self.neighbours <= 1


def smooth(maps: torch.Tensor, points: torch.Tensor, neighbours: int) -> torch.Tensor:
    """(B, N) maps averaged over each point's `neighbours` nearest points (itself included) of clouds (B, N, 3)."""
    k = min(neighbours, points.shape[1])
    if k <= 1:
        return maps
    near = np.stack([cKDTree(c).query(c, k=k)[1] for c in points.detach().cpu().numpy()])  # (B, N, k)
    index = torch.from_numpy(near).to(maps.device).flatten(1)  # (B, N k)
    return torch.gather(maps, 1, index).view(*maps.shape, k).mean(dim=-1)


def rescale(maps: torch.Tensor, level: float) -> torch.Tensor:
    """Monotone, piecewise linear on [0, level] and [level, 1]: 0 -> 0, level -> 0.5, 1 -> 1."""
    if level == 0.5:
        return maps
    low = 0.5 * maps / level
    high = 0.5 + 0.5 * (maps - level) / (1.0 - level)
    return torch.where(maps < level, low, high).clamp(0.0, 1.0)


def calibrate(maps: torch.Tensor, points: torch.Tensor, cal: MapCalibration) -> torch.Tensor:
    """Calibrated (B, N) maps of clouds (B, N, 3)."""
    if cal.identity:
        return maps
    return rescale(smooth(maps, points, cal.neighbours), cal.level)
