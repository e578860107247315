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

    @property
    def newest(self) -> float | None:
        return self._stamps[-1] if self._stamps else None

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
class _Pending:
    depth: np.ndarray
    stamp: float
    frame_id: str
    arrived: float


@dataclass
class FrameCollector:
    """Validated frames waiting to be fused, and the counts of accepted and skipped ones.

    Frames may arrive before their CameraInfo or pose (topics are not ordered across each
    other), so a frame waits up to `max_wait` seconds for what it lacks before it is skipped.
    """

    window: int = 0  # > 0: keep only the newest `window` frames (sliding window)
    min_valid_fraction: float = 0.01
    max_wait: float = 1.0
    frames: list[CameraFrame] = field(default_factory=list)
    pending: list[_Pending] = field(default_factory=list)
    skipped: Counter = field(default_factory=Counter)
    accepted: int = 0
    last_reason: str = ""

    def submit(self, depth: np.ndarray, stamp: float, frame_id: str, now: float) -> None:
        valid = float(np.mean(depth > 0))
        if valid < self.min_valid_fraction:
            self.skip(FrameError("no_valid_depth", f"only {valid:.1%} of the pixels have depth"))
            return
        self.pending.append(_Pending(depth, stamp, frame_id, now))

    def process(self, intrinsics: Intrinsics | None, poses: PoseHistory, now: float,
                final: bool = False) -> tuple[int, list[FrameError]]:
        """Accept every pending frame that now has what it needs; skip the hopeless and the timed-out."""
        accepted, errors, keep = 0, [], []
        for p in self.pending:
            try:
                self._accept(p, intrinsics, poses)
                accepted += 1
            except FrameError as exc:
                waitable = exc.kind in ("no_camera_info", "missing_pose") or (
                    exc.kind == "stale_pose" and (poses.newest or -np.inf) < p.stamp + poses.max_age)
                if waitable and not final and now - p.arrived < self.max_wait:
                    keep.append(p)
                else:
                    self.skip(exc)
                    errors.append(exc)
        self.pending = keep
        return accepted, errors

    def _accept(self, p: _Pending, intrinsics: Intrinsics | None, poses: PoseHistory) -> None:
        if intrinsics is None:
            raise FrameError("no_camera_info", "no CameraInfo received yet")
        if p.depth.shape != (intrinsics.height, intrinsics.width):
            raise FrameError("size_mismatch", f"depth is {p.depth.shape[1]}x{p.depth.shape[0]} but CameraInfo "
                                              f"says {intrinsics.width}x{intrinsics.height}")
        frame = CameraFrame(p.depth, intrinsics, poses.at(p.stamp), stamp=p.stamp, frame_id=p.frame_id)
        self.accepted += 1
        self.frames.append(frame)
        if self.window > 0:
            del self.frames[: max(0, len(self.frames) - self.window)]

    def skip(self, exc: FrameError) -> None:
        self.skipped[exc.kind] += 1
        self.last_reason = str(exc)

    def clear(self) -> None:
        self.frames.clear()
        self.pending.clear()
