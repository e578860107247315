"""Data classes that cross module lines."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DexGrasp:
    """A dexterous grasp: the hand root frame's pose in `frame` and the joint angles.

    rotation: (3, 3) matrix; translation: (3,) metres; joints: radians in the
    hand model's convention (not a driver's), in the order of `joint_names`.
    """

    hand: str
    rotation: np.ndarray
    translation: np.ndarray
    joints: np.ndarray
    joint_names: tuple[str, ...]
    frame: str = "world"

    def __post_init__(self) -> None:
        r = np.asarray(self.rotation, dtype=float)
        if r.shape != (3, 3) or not np.all(np.isfinite(r)):
            raise ValueError(f"grasp rotation must be a finite 3x3 matrix, got shape {r.shape}")
        if not np.allclose(r @ r.T, np.eye(3), atol=1e-5) or np.linalg.det(r) < 0:
            raise ValueError("grasp rotation is not a proper rotation matrix")
        t = np.asarray(self.translation, dtype=float)
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise ValueError(f"grasp translation must be 3 finite values, got {t.shape}")
        q = np.asarray(self.joints, dtype=float)
        if q.shape != (len(self.joint_names),) or not np.all(np.isfinite(q)):
            raise ValueError(f"grasp of {self.hand} needs {len(self.joint_names)} finite joint values, got {q.shape}")
        object.__setattr__(self, "rotation", r)
        object.__setattr__(self, "translation", t)
        object.__setattr__(self, "joints", q)
        object.__setattr__(self, "joint_names", tuple(self.joint_names))
