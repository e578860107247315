"""An object's signed distance field on a regular grid, sampled differentiably."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F
from scipy.spatial import cKDTree


@dataclass
class SdfGrid:
    """values[i, j, k] = signed distance (m, negative inside) at origin + voxel * (i, j, k)."""

    values: torch.Tensor  # (X, Y, Z)
    origin: torch.Tensor  # (3,)
    voxel: float

    def __post_init__(self) -> None:
        if self.values.dim() != 3 or min(self.values.shape) < 2:
            raise ValueError(f"SDF grid values must be (X, Y, Z) with each >= 2, got {tuple(self.values.shape)}")
        if not (self.voxel > 0):
            raise ValueError("voxel size must be positive")

    @property
    def extent(self) -> torch.Tensor:
        return torch.tensor(self.values.shape, dtype=self.values.dtype, device=self.values.device) - 1

    def query(self, points: torch.Tensor) -> torch.Tensor:
        """Trilinear signed distance at points (..., 3); outside the grid, plus the distance to the grid box."""
        shape = points.shape[:-1]
        p = points.reshape(1, -1, 1, 1, 3).to(self.values.dtype)
        cell = (p - self.origin) / self.voxel  # continuous voxel coordinates
        norm = cell / self.extent * 2 - 1
        grid = self.values.permute(2, 1, 0)[None, None]  # (1, 1, Z, Y, X): grid_sample's (x, y, z) = (i, j, k)
        inside = F.grid_sample(grid, norm, mode="bilinear", padding_mode="border", align_corners=True)
        outside = (torch.relu(-cell) + torch.relu(cell - self.extent)).norm(dim=-1) * self.voxel
        return (inside.reshape(-1) + outside.reshape(-1)).reshape(shape)

    @staticmethod
    def from_function(fn, lo, hi, resolution: int = 64, dtype=torch.float32) -> SdfGrid:
        """Sample an analytic signed distance function fn(points (N, 3) numpy) -> (N,) on a cube grid."""
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        voxel = float(np.max(hi - lo) / (resolution - 1))
        axes = [lo[i] + voxel * np.arange(resolution) for i in range(3)]
        pts = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
        values = torch.tensor(fn(pts).reshape(resolution, resolution, resolution), dtype=dtype)
        return SdfGrid(values, torch.tensor(lo, dtype=dtype), voxel)

    @staticmethod
    def from_points(points: np.ndarray, normals: np.ndarray, resolution: int = 64, margin: float = 0.03,
                    dtype=torch.float32) -> SdfGrid:
        """Approximate SDF of an oriented point cloud: distance to the nearest point, signed by its normal."""
        points, normals = np.asarray(points, float), np.asarray(normals, float)
        if points.ndim != 2 or points.shape[1] != 3 or normals.shape != points.shape or len(points) < 4:
            raise ValueError(f"need (N, 3) points and matching normals, got {points.shape} and {normals.shape}")
        tree = cKDTree(points)
        lo, hi = points.min(0) - margin, points.max(0) + margin

        def fn(q: np.ndarray) -> np.ndarray:
            d, i = tree.query(q, workers=-1)
            side = np.einsum("ij,ij->i", q - points[i], normals[i])
            return np.where(side < 0, -d, d)

        return SdfGrid.from_function(fn, lo, hi, resolution, dtype)
