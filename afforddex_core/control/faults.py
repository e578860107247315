"""Fault injection for the mock drivers, so tests can break them on purpose."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FaultConfig:
    """Each time is seconds after the driver started; a negative time disables that fault."""

    silence_after_s: float = -1.0  # stop publishing states (the driver looks dead)
    freeze_after_s: float = -1.0  # keep publishing, but stop moving (a stalled joint)
    crash_after_s: float = -1.0  # exit the process with status 1
    noise_std: float = 0.0  # Gaussian noise (rad) on published positions
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("silence_after_s", "freeze_after_s", "crash_after_s", "noise_std"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite")
        if self.noise_std < 0.0:
            raise ValueError(f"noise_std must be >= 0, got {self.noise_std}")


class FaultClock:
    """Answers, at a time since start, which faults are active."""

    def __init__(self, config: FaultConfig) -> None:
        self.config = config
        self._rng = np.random.default_rng(config.seed)

    @staticmethod
    def _after(limit: float, elapsed: float) -> bool:
        return limit >= 0.0 and elapsed >= limit

    def silenced(self, elapsed: float) -> bool:
        return self._after(self.config.silence_after_s, elapsed)

    def frozen(self, elapsed: float) -> bool:
        return self._after(self.config.freeze_after_s, elapsed)

    def crashed(self, elapsed: float) -> bool:
        return self._after(self.config.crash_after_s, elapsed)

    def noisy(self, positions: np.ndarray) -> np.ndarray:
        if self.config.noise_std <= 0.0:
            return positions
        return positions + self._rng.normal(0.0, self.config.noise_std, size=positions.shape)
