"""Normals of an object cloud, turned the way the dataset's are: away from the object (outwards)."""

from __future__ import annotations

import numpy as np
import torch

NORMAL_RADIUS = 0.012  # m: the neighbourhood of each local plane (cloud_fusion's too)
NORMAL_NEIGHBOURS = 30


def outward_normals(points: np.ndarray, radius: float = NORMAL_RADIUS, neighbours: int = NORMAL_NEIGHBOURS) -> np.ndarray:
    """(N, 3) float32 unit normals of a cloud (N, 3): open3d's local-plane estimate, each turned away from the
    cloud's centroid (the dataset's mesh normals point away from it at 99 % of the points)."""
    import open3d as o3d  # here: the planner imports this module and needs open3d only for such an AFM

    points = np.asarray(points)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"points must be (N, 3), got {points.shape}")
    if len(points) < 3:
        raise ValueError(f"need at least 3 points for normals, got {len(points)}")
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.ascontiguousarray(points, dtype=np.float64)))
    cloud.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=radius, max_nn=neighbours))
    normals = np.asarray(cloud.normals)
    inward = np.einsum("ij,ij->i", normals, points - points.mean(axis=0)) < 0
    normals[inward] *= -1.0
    return normals.astype(np.float32)


def batch_outward_normals(points: torch.Tensor) -> torch.Tensor:
    """(B, N, 3) float32 outward normals of clouds (B, N, 3), on the clouds' device."""
    return torch.stack([torch.from_numpy(outward_normals(p.cpu().numpy())) for p in points]).to(points.device)
