"""Camera intrinsics and frames. Camera frames follow the optical convention:
z forward, x right, y down (ROS *_optical_frame, OpenCV). Poses are world_from_camera."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Intrinsics:
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    def __post_init__(self) -> None:
        if self.width <= 0 or self.height <= 0 or self.fx <= 0 or self.fy <= 0:
            raise ValueError(f"bad intrinsics {self}")

    @staticmethod
    def default() -> Intrinsics:
        """A 640x480 depth camera with a ~56 deg horizontal field of view."""
        return Intrinsics(640, 480, 600.0, 600.0, 319.5, 239.5)

    @property
    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class CameraFrame:
    """One depth frame: depth in metres (0 or NaN = no return), intrinsics, world_from_camera pose."""

    depth: np.ndarray  # (H, W) float32
    intrinsics: Intrinsics
    pose: np.ndarray  # (4, 4)
    rgb: np.ndarray | None = None  # (H, W, 3) uint8
    stamp: float = 0.0
    frame_id: str = "camera"

    def __post_init__(self) -> None:
        d = np.asarray(self.depth)
        k = self.intrinsics
        if d.shape != (k.height, k.width):
            raise ValueError(f"depth is {d.shape[1] if d.ndim > 1 else '?'}x{d.shape[0]}, intrinsics say "
                             f"{k.width}x{k.height}")
        if not np.issubdtype(d.dtype, np.floating):
            raise ValueError(f"depth must be float metres, got {d.dtype} (convert 16UC1 millimetres first)")
        p = np.asarray(self.pose, dtype=float)
        if p.shape != (4, 4) or not np.all(np.isfinite(p)):
            raise ValueError("camera pose must be a finite 4x4 matrix")
        if not np.allclose(p[:3, :3] @ p[:3, :3].T, np.eye(3), atol=1e-4):
            raise ValueError("camera pose rotation is not orthonormal")
        if self.rgb is not None and np.asarray(self.rgb).shape != (k.height, k.width, 3):
            raise ValueError(f"rgb must be ({k.height}, {k.width}, 3), got {np.asarray(self.rgb).shape}")

    @property
    def valid_fraction(self) -> float:
        d = self.depth
        return float(np.mean(np.isfinite(d) & (d > 0)))


def look_at(eye, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """world_from_camera for an optical camera at `eye` looking at `target` (image up ~ world `up`)."""
    eye, target, up = (np.asarray(v, dtype=float) for v in (eye, target, up))
    z = target - eye
    z /= np.linalg.norm(z)
    if abs(np.dot(z, up)) > 0.999:  # looking straight along up: pick another image-up
        up = np.array([0.0, 1.0, 0.0]) if abs(z[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(z, up)  # right = forward x up ... with y down
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    pose = np.eye(4)
    pose[:3, :3] = np.stack([x, y, z], axis=1)
    pose[:3, 3] = eye
    return pose
