"""Pair incoming depth frames with camera poses by stamp, count what had to be skipped and why."""

from __future__ import annotations

import bisect
from collections import Counter, deque
from dataclasses import dataclass, field

import numpy as np

from afforddex_core.perception.camera import CameraFrame, Intrinsics
from afforddex_core.perception.ros_formats import FrameError


class PoseHistory:
    """Recent (stamp, world_from_camera) pairs; the pose for a frame is the one nearest its stamp."""

    def __init__(self, max_age: float = 0.05, capacity: int = 2000) -> None:
        self.max_age = max_age
        self._stamps: deque[float] = deque(maxlen=capacity)
        self._poses: deque[np.ndarray] = deque(maxlen=capacity)

    def add(self, stamp: float, pose: np.ndarray) -> None:
        if self._stamps and stamp < self._stamps[-1]:  # time went back (bag loop): start over
            self._stamps.clear()
            self._poses.clear()
        self._stamps.append(stamp)
        self._poses.append(pose)

    def at(self, stamp: float) -> np.ndarray:
        if not self._stamps:
            raise FrameError("missing_pose", "no camera pose received yet")
        stamps = list(self._stamps)
        i = bisect.bisect_left(stamps, stamp)
        best = min((j for j in (i - 1, i) if 0 <= j < len(stamps)), key=lambda j: abs(stamps[j] - stamp))
        gap = abs(stamps[best] - stamp)
        if gap > self.max_age:
            raise FrameError("stale_pose", f"nearest camera pose is {gap * 1e3:.0f} ms from the frame "
                                           f"(allowed {self.max_age * 1e3:.0f} ms)")
        return self._poses[best]


@dataclass
class FrameCollector:
    """Validated frames waiting to be fused, and the counts of accepted and skipped ones."""

    window: int = 0  # > 0: keep only the newest `window` frames (sliding window)
    min_valid_fraction: float = 0.01
    frames: list[CameraFrame] = field(default_factory=list)
    skipped: Counter = field(default_factory=Counter)
    accepted: int = 0
    last_reason: str = ""

    def offer(self, depth: np.ndarray, intrinsics: Intrinsics | None, pose_history: PoseHistory, stamp: float,
              frame_id: str) -> CameraFrame:
        """Validate one frame; raise FrameError (after counting it) when it cannot be used."""
        try:
            if intrinsics is None:
                raise FrameError("no_camera_info", "no CameraInfo received yet")
            if depth.shape != (intrinsics.height, intrinsics.width):
                raise FrameError("size_mismatch", f"depth is {depth.shape[1]}x{depth.shape[0]} but CameraInfo "
                                                  f"says {intrinsics.width}x{intrinsics.height}")
            valid = np.mean(depth > 0)
            if valid < self.min_valid_fraction:
                raise FrameError("no_valid_depth", f"only {valid:.1%} of the pixels have depth")
            frame = CameraFrame(depth, intrinsics, pose_history.at(stamp), stamp=stamp, frame_id=frame_id)
        except FrameError as exc:
            self.skip(exc)
            raise
        self.accepted += 1
        self.frames.append(frame)
        if self.window > 0:
            del self.frames[: max(0, len(self.frames) - self.window)]
        return frame

    def skip(self, exc: FrameError) -> None:
        self.skipped[exc.kind] += 1
        self.last_reason = str(exc)

    def clear(self) -> None:
        self.frames.clear()
