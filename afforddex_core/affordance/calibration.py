"""Calibration of AFM maps: optional smoothing over each point's nearest neighbours, then a monotone
piecewise-linear map in [0, 1] that sends a raw level to 0.5: one chosen level for every map, or each map's own
Otsu level (the cut that best splits its values into two classes, `otsu_levels`).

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
    otsu: bool = False  # each map's own Otsu level instead of `level` (`level` stays for a constant map)

    def __post_init__(self) -> None:
        if not 0.0 < self.level < 1.0:
            raise ValueError(f"calibration level must lie in (0, 1), got {self.level}")
        if self.neighbours < 0:
            raise ValueError(f"smoothing neighbours must be >= 0, got {self.neighbours}")

    @property
    def identity(self) -> bool:
        return self.level == 0.5 and self.neighbours <= 1 and not self.otsu

    def words(self) -> str:
        """The calibration in words, for cards and reports."""
        level = f"each map's Otsu level (a constant map's: {self.level:g})" if self.otsu else f"raw level {self.level:g}"
        return f"smoothing over {self.neighbours} nearest points, {level} -> 0.5"


def smooth(maps: torch.Tensor, points: torch.Tensor, neighbours: int) -> torch.Tensor:
    """(B, N) maps averaged over each point's `neighbours` nearest points (itself included) of clouds (B, N, 3)."""
    k = min(neighbours, points.shape[1])
    if k <= 1:
        return maps
    near = np.stack([cKDTree(c).query(c, k=k)[1] for c in points.detach().cpu().numpy()])  # (B, N, k)
    index = torch.from_numpy(near).to(maps.device).flatten(1)  # (B, N k)
    return torch.gather(maps, 1, index).view(*maps.shape, k).mean(dim=-1)


def otsu_levels(maps: torch.Tensor, fallback: float = 0.5, bins: int = 64) -> torch.Tensor:
    """(B, 1) Otsu level of each of the (B, N) maps: of the cuts between `bins` equal bins over the map's own
    range, the one with the largest between-class variance; `fallback` for a map with one value."""
    lo, hi = maps.amin(dim=1, keepdim=True), maps.amax(dim=1, keepdim=True)
    span = hi - lo
    flat = span[:, 0] <= 1e-6
    safe = torch.where(flat[:, None], torch.ones_like(span), span)
    index = ((maps - lo) / safe * bins).long().clamp(0, bins - 1)
    counts = torch.zeros(maps.shape[0], bins, dtype=maps.dtype, device=maps.device).scatter_add_(1, index, torch.ones_like(maps))
    centres = (torch.arange(bins, dtype=maps.dtype, device=maps.device) + 0.5) / bins
    w0 = counts.cumsum(dim=1)[:, :-1]  # points below the cut after bin i
    s0 = (counts * centres).cumsum(dim=1)[:, :-1]
    n, total = counts.sum(dim=1, keepdim=True), (counts * centres).sum(dim=1, keepdim=True)
    w1 = n - w0
    between = w0 * w1 * (s0 / w0.clamp_min(1) - (total - s0) / w1.clamp_min(1)) ** 2
    cut = (between.argmax(dim=1, keepdim=True) + 1).to(maps.dtype) / bins
    level = (lo + cut * span).clamp(1e-3, 1.0 - 1e-3)
    return torch.where(flat[:, None], torch.full_like(level, fallback), level)


def rescale(maps: torch.Tensor, level: float | torch.Tensor) -> torch.Tensor:
    """Monotone, piecewise linear on [0, level] and [level, 1]: 0 -> 0, level -> 0.5, 1 -> 1. `level` is one
    number or one per map, (B, 1)."""
    if isinstance(level, float) and level == 0.5:
        return maps
    low = 0.5 * maps / level
    high = 0.5 + 0.5 * (maps - level) / (1.0 - level)
    return torch.where(maps < level, low, high).clamp(0.0, 1.0)


def calibrate(maps: torch.Tensor, points: torch.Tensor, cal: MapCalibration) -> torch.Tensor:
    """Calibrated (B, N) maps of clouds (B, N, 3)."""
    if cal.identity:
        return maps
    smoothed = smooth(maps, points, cal.neighbours)
    return rescale(smoothed, otsu_levels(smoothed, cal.level) if cal.otsu else cal.level)
