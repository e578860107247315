"""Depth images to world points."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from afforddex_core.perception.camera import CameraFrame, Intrinsics


@lru_cache(maxsize=16)
def _pixel_rays(k: Intrinsics) -> np.ndarray:
    """(H, W, 3) float32 camera-frame rays with z = 1, one per pixel."""
    u, v = np.meshgrid(np.arange(k.width, dtype=np.float32), np.arange(k.height, dtype=np.float32))
    return np.stack([(u - k.cx) / k.fx, (v - k.cy) / k.fy, np.ones_like(u)], axis=-1)


def depth_to_points(frame: CameraFrame, min_depth: float = 0.05, max_depth: float = 3.0,
                    roi: tuple[int, int, int, int] | None = None, stride: int = 1) -> np.ndarray:
    """(N, 3) float32 world points of the frame's valid pixels.

    `roi` = (u0, v0, u1, v1) limits the pixels; `stride` takes every n-th row and column.
    """
    k = frame.intrinsics
    u0, v0, u1, v1 = roi if roi is not None else (0, 0, k.width, k.height)
    d = np.asarray(frame.depth[v0:v1:stride, u0:u1:stride], dtype=np.float32)
    valid = (d > min_depth) & (d < max_depth)  # NaN compares false
    cam = _pixel_rays(k)[v0:v1:stride, u0:u1:stride][valid] * d[valid][:, None]
    r = frame.pose[:3, :3].astype(np.float32)
    return cam @ r.T + frame.pose[:3, 3].astype(np.float32)


def box_depth_range(frame: CameraFrame, lo, hi) -> tuple[float, float]:
    """Smallest and largest camera depth of a world box's corners (bounds for the box's pixels)."""
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    inv = np.linalg.inv(frame.pose)
    z = corners @ inv[2, :3] + inv[2, 3]
    return float(z.min()), float(z.max())


def box_roi(frame: CameraFrame, lo, hi, pad: int = 2) -> tuple[int, int, int, int] | None:
    """Pixel bounds of a world box's projection (None when it is behind the camera or off the image)."""
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    inv = np.linalg.inv(frame.pose)
    cam = corners @ inv[:3, :3].T + inv[:3, 3]
    if np.any(cam[:, 2] <= 1e-3):
        return (0, 0, frame.intrinsics.width, frame.intrinsics.height)  # box straddles the camera plane
    k = frame.intrinsics
    u = k.fx * cam[:, 0] / cam[:, 2] + k.cx
    v = k.fy * cam[:, 1] / cam[:, 2] + k.cy
    u0, u1 = int(max(0, np.floor(u.min()) - pad)), int(min(k.width, np.ceil(u.max()) + pad + 1))
    v0, v1 = int(max(0, np.floor(v.min()) - pad)), int(min(k.height, np.ceil(v.max()) + pad + 1))
    if u0 >= u1 or v0 >= v1:
        return None
    return (u0, v0, u1, v1)
