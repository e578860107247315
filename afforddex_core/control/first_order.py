"""First-order joint response, as a position-controlled servo hand behaves.

dq/dt = (target - q) / tau, integrated exactly over each step, with the
target clamped to the joint limits.
"""

from __future__ import annotations

import math

import numpy as np

from afforddex_core.robots.joints import JointGroup


class FirstOrderJoints:
    def __init__(self, group: JointGroup, time_constant: float, initial: np.ndarray | None = None) -> None:
        if not (math.isfinite(time_constant) and time_constant > 0.0):
            raise ValueError(f"time_constant must be positive, got {time_constant}")
        self.group = group
        self.time_constant = float(time_constant)
        start = np.zeros(len(group)) if initial is None else np.asarray(initial, dtype=float)
        if start.shape != (len(group),) or not np.all(np.isfinite(start)):
            raise ValueError(f"initial positions must be {len(group)} finite values")
        self.positions = group.clamp(start)
        self.velocities = np.zeros(len(group))
        self.target = self.positions.copy()

    def set_target(self, target: np.ndarray) -> list[str]:
        """Set a new target; NaN entries keep their old target. Returns the joints clamped."""
        target = np.asarray(target, dtype=float)
        if target.shape != (len(self.group),):
            raise ValueError(f"target must have {len(self.group)} values, got {target.shape}")
        keep = ~np.isfinite(target)
        merged = np.where(keep, self.target, target)
        clamped = self.group.outside_limits(merged)
        self.target = self.group.clamp(merged)
        return clamped

    def step(self, dt: float) -> None:
        if dt <= 0.0:
            return
        alpha = 1.0 - math.exp(-dt / self.time_constant)
        error = self.target - self.positions
        self.positions = self.positions + alpha * error
        self.velocities = (self.target - self.positions) / self.time_constant
