"""Fuse several depth frames into one scene cloud.

Method: back-project every frame (only the pixels whose rays can hit the
workspace box), concatenate, crop to the box, voxel-downsample, remove
statistical outliers, estimate normals oriented toward the cameras, and
farthest-point-sample a fixed count for the models. Concatenate + voxel was
chosen over TSDF: with the paper's five views it is about 10x faster here and
keeps thin parts (handles, blades) that a 3 mm TSDF smooths away; the few
misregistered points it lets through are what the outlier filter is for.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import fpsample
import numpy as np
import open3d as o3d

from afforddex_core.perception.camera import CameraFrame
from afforddex_core.perception.depth import box_depth_range, box_roi, depth_to_points


@dataclass(frozen=True)
class FusionConfig:
    workspace_lo: tuple[float, float, float] = (-0.3, -0.3, 0.004)  # table top at z = 0 is cut away
    workspace_hi: tuple[float, float, float] = (0.3, 0.3, 0.5)
    voxel: float = 0.002
    outlier_neighbours: int = 16
    outlier_std: float = 2.5
    num_points: int = 4096
    normal_radius: float = 0.012
    min_depth: float = 0.05
    max_depth: float = 3.0
    pixel_stride: int = 2  # every 2nd row/column: ~1.4 mm spacing at 0.4 m, below the 3 mm voxel

    def __post_init__(self) -> None:
        if not np.all(np.asarray(self.workspace_hi) > np.asarray(self.workspace_lo)):
            raise ValueError("workspace_hi must exceed workspace_lo on every axis")
        if self.voxel <= 0 or self.num_points <= 0 or self.outlier_neighbours < 2:
            raise ValueError(f"bad fusion config {self}")
        if self.pixel_stride < 1:
            raise ValueError("pixel_stride must be >= 1")


@dataclass(frozen=True)
class SceneCloud:
    points: np.ndarray  # (N, 3) float32, world frame
    normals: np.ndarray  # (N, 3) float32, unit, toward the cameras
    frame_id: str = "world"
    stamp: float = 0.0


def fuse_frames(frames: Sequence[CameraFrame], config: FusionConfig = FusionConfig()) -> SceneCloud:
    if not frames:
        raise ValueError("no frames to fuse")
    lo, hi = np.asarray(config.workspace_lo), np.asarray(config.workspace_hi)
    chunks = []
    for f in frames:
        roi = box_roi(f, lo, hi)
        if roi is None:
            continue
        near, far = box_depth_range(f, lo, hi)
        pts = depth_to_points(f, max(config.min_depth, near), min(config.max_depth, far), roi, config.pixel_stride)
        pts = pts[np.all((pts >= lo) & (pts <= hi), axis=1)]
        chunks.append(pts)
    points = np.concatenate(chunks) if chunks else np.zeros((0, 3))
    if len(points) < config.num_points:
        raise ValueError(f"only {len(points)} points inside the workspace from {len(frames)} frames; "
                         f"need at least {config.num_points}")
    # open3d's fast path needs contiguous float64 arrays
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.ascontiguousarray(points, dtype=np.float64)))
    pcd = pcd.voxel_down_sample(config.voxel)
    pcd, _ = pcd.remove_statistical_outlier(config.outlier_neighbours, config.outlier_std)
    down = np.asarray(pcd.points)
    down = down[np.lexsort(down.T[::-1])]  # open3d's voxel order varies run to run; sampling must not
    if len(down) < config.num_points:
        raise ValueError(f"only {len(down)} points after voxel filtering; need {config.num_points} "
                         f"(lower voxel or num_points)")
    idx = fpsample.bucket_fps_kdline_sampling(down, config.num_points, h=5, start_idx=0)  # not a random start
    sub = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.ascontiguousarray(down[idx])))
    sub.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=config.normal_radius, max_nn=30))
    normals = np.asarray(sub.normals)
    normals = _orient_toward_seeing_camera(down[idx], normals, frames)
    return SceneCloud(down[idx].astype(np.float32), normals.astype(np.float32))


def _orient_toward_seeing_camera(points: np.ndarray, normals: np.ndarray, frames: Sequence[CameraFrame],
                                 tolerance: float = 0.01) -> np.ndarray:
    """Flip each normal to face a camera that sees its point (its depth there matches within `tolerance`)."""
    best = np.zeros(len(points))
    for f in frames:
        inv = np.linalg.inv(f.pose)
        cam = points @ inv[:3, :3].T + inv[:3, 3]
        k = f.intrinsics
        z = np.maximum(cam[:, 2], 1e-6)
        u = np.round(k.fx * cam[:, 0] / z + k.cx).astype(int)
        v = np.round(k.fy * cam[:, 1] / z + k.cy).astype(int)
        inside = (cam[:, 2] > 0) & (u >= 0) & (u < k.width) & (v >= 0) & (v < k.height)
        seen = np.zeros(len(points), bool)
        seen[inside] = np.abs(f.depth[v[inside], u[inside]] - cam[inside, 2]) < tolerance
        view = f.pose[:3, 3] - points
        dot = np.einsum("ij,ij->i", normals, view) / np.linalg.norm(view, axis=1)
        better = seen & (np.abs(dot) > np.abs(best))
        best[better] = dot[better]
    out = normals.copy()
    out[best < 0] *= -1
    return out
