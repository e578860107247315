"""ROS message layouts as plain numpy (no rclpy): depth images, camera info, poses.

Shared by the nodes (rclpy messages) and the bag tools (rosbags messages), which
carry the same field names.
"""

from __future__ import annotations

import numpy as np

from afforddex_core.geometry.rotations import matrix_to_quat, quat_to_matrix, transform
from afforddex_core.perception.camera import Intrinsics

DEPTH_ENCODINGS = {"16UC1": (np.uint16, 1e-3), "mono16": (np.uint16, 1e-3), "32FC1": (np.float32, 1.0)}


class FrameError(ValueError):
    """A frame that cannot be used: `kind` is counted on diagnostics, the message is logged."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(message)
        self.kind = kind


def decode_depth(encoding: str, height: int, width: int, step: int, data: bytes | bytearray | memoryview,
                 is_bigendian: bool = False) -> np.ndarray:
    """Depth in metres (float32, NaN-free: no return = 0) from an Image's fields."""
    if encoding not in DEPTH_ENCODINGS:
        raise FrameError("bad_encoding", f"unsupported depth encoding '{encoding}' (expected {sorted(DEPTH_ENCODINGS)})")
    dtype, scale = DEPTH_ENCODINGS[encoding]
    item = np.dtype(dtype).itemsize
    if height <= 0 or width <= 0:
        raise FrameError("size_mismatch", f"empty depth image {width}x{height}")
    if step < width * item or len(data) < step * height:
        raise FrameError("size_mismatch", f"depth image data ({len(data)} bytes, step {step}) is too short for {width}x{height} "
                         f"{encoding}")
    raw = np.frombuffer(bytes(data[: step * height]), dtype=np.uint8).reshape(height, step)[:, : width * item]
    arr = raw.copy().view(np.dtype(dtype).newbyteorder(">" if is_bigendian else "<")).reshape(height, width)
    depth = arr.astype(np.float32) * np.float32(scale)
    depth[~np.isfinite(depth)] = 0.0
    return depth


def encode_depth_16uc1(depth_m: np.ndarray) -> tuple[int, int, int, bytes]:
    """(height, width, step, data) of a 16UC1 image in millimetres (0 = no return)."""
    d = np.nan_to_num(np.asarray(depth_m, dtype=np.float64), nan=0.0, posinf=0.0, neginf=0.0)
    mm = np.clip(np.round(d * 1000.0), 0, 65535).astype("<u2")
    return mm.shape[0], mm.shape[1], mm.shape[1] * 2, mm.tobytes()


def intrinsics_from_camera_info(width: int, height: int, k) -> Intrinsics:
    k = np.asarray(k, dtype=float).reshape(-1)
    if k.size != 9 or not np.all(np.isfinite(k)) or k[0] <= 0 or k[4] <= 0:
        raise FrameError("bad_camera_info", f"camera info has no usable K matrix: {list(k)}")
    if width <= 0 or height <= 0:
        raise FrameError("bad_camera_info", f"camera info gives an image size of {width}x{height}")
    return Intrinsics(int(width), int(height), float(k[0]), float(k[4]), float(k[2]), float(k[5]))


def pose_to_matrix(position, orientation_xyzw) -> np.ndarray:
    """4x4 from a ROS Pose's position and orientation (x, y, z, w)."""
    q = np.asarray(orientation_xyzw, dtype=float)
    p = np.asarray(position, dtype=float)
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(p))) or np.linalg.norm(q) < 1e-6:
        raise FrameError("bad_pose", "pose has NaN/inf or a zero quaternion")
    return transform(quat_to_matrix([q[3], q[0], q[1], q[2]]), p)


def matrix_to_pose(m: np.ndarray) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
    """(position, orientation xyzw) of a 4x4."""
    w, x, y, z = matrix_to_quat(m[:3, :3])
    return tuple(float(v) for v in m[:3, 3]), (float(x), float(y), float(z), float(w))


RGB_ENCODINGS = {"rgb8": (3, False), "bgr8": (3, True), "rgba8": (4, False), "bgra8": (4, True)}


def decode_rgb(encoding: str, height: int, width: int, step: int, data: bytes | bytearray | memoryview) -> np.ndarray:
    """An (H, W, 3) uint8 RGB array from an Image's fields (rgb8, bgr8, rgba8, bgra8)."""
    if encoding not in RGB_ENCODINGS:
        raise FrameError("bad_encoding", f"unsupported colour encoding '{encoding}' (expected {sorted(RGB_ENCODINGS)})")
    channels, reversed_order = RGB_ENCODINGS[encoding]
    if height <= 0 or width <= 0 or step < width * channels or len(data) < step * height:
        raise FrameError("bad_size", f"colour image {width}x{height}, step {step}, has {len(data)} bytes")
    rows = np.frombuffer(bytes(data[: step * height]), dtype=np.uint8).reshape(height, step)
    pixels = rows[:, : width * channels].reshape(height, width, channels)[..., :3]
    return np.ascontiguousarray(pixels[..., ::-1] if reversed_order else pixels)
