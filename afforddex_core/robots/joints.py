"""Joint descriptions shared by every robot model: limits as data."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class JointSpec:
    """One actuated joint: position limits (rad) and velocity limit (rad/s).

    Continuous joints carry the +-2 pi cap that ros2_control applies to them.
    """

    name: str
    lower: float
    upper: float
    max_velocity: float
    continuous: bool = False

    def __post_init__(self) -> None:
        if not self.name:
            raise ValueError("joint name must not be empty")
        if not (math.isfinite(self.lower) and math.isfinite(self.upper)) or self.lower >= self.upper:
            raise ValueError(f"joint {self.name}: bad limits [{self.lower}, {self.upper}]")
        if not (math.isfinite(self.max_velocity) and self.max_velocity > 0.0):
            raise ValueError(f"joint {self.name}: max_velocity must be positive, got {self.max_velocity}")


@dataclass(frozen=True)
class JointGroup:
    """An ordered set of joints, e.g. the six arm joints or the 16 hand joints."""

    joints: tuple[JointSpec, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def lower(self) -> np.ndarray:
        return np.array([j.lower for j in self.joints])

    @property
    def upper(self) -> np.ndarray:
        return np.array([j.upper for j in self.joints])

    @property
    def max_velocity(self) -> np.ndarray:
        return np.array([j.max_velocity for j in self.joints])

    def __len__(self) -> int:
        return len(self.joints)

    def index_map(self, names: Sequence[str]) -> list[int]:
        """Index into this group of each name; raises KeyError naming unknown joints."""
        own = {n: i for i, n in enumerate(self.names)}
        unknown = [n for n in names if n not in own]
        if unknown:
            raise KeyError(f"unknown joints {unknown}; expected {list(self.names)}")
        return [own[n] for n in names]

    def clamp(self, q: np.ndarray) -> np.ndarray:
        return np.clip(np.asarray(q, dtype=float), self.lower, self.upper)

    def outside_limits(self, q: np.ndarray, tol: float = 1e-9) -> list[str]:
        """Names of joints whose value in q (J,), or in any row of q (..., J), lies outside the limits."""
        q = np.asarray(q, dtype=float)
        bad = (q < self.lower - tol) | (q > self.upper + tol)
        return [self.names[i] for i in np.flatnonzero(bad.reshape(-1, bad.shape[-1]).any(axis=0))]
