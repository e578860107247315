"""The robot's latest measured joints, from its arm and hand JointState topics: where the planner's execution
check starts its motion plans (as grasp_dispatch starts from them)."""

from __future__ import annotations

import threading
import time
from collections.abc import Sequence

import numpy as np


class LatestRobotState:
    """Keeps the newest arm and hand JointState; `get` gives their joints in the given order when both are recent."""

    def __init__(self, arm_names: Sequence[str], hand_names: Sequence[str], max_age_s: float) -> None:
        self.arm_names, self.hand_names, self.max_age_s = list(arm_names), list(hand_names), max_age_s
        self._lock = threading.Lock()
        self._latest: dict[str, tuple[object, float]] = {}

    def on_arm(self, msg) -> None:
        self._keep("arm", msg)

    def on_hand(self, msg) -> None:
        self._keep("hand", msg)

    def _keep(self, which: str, msg) -> None:
        with self._lock:
            self._latest[which] = (msg, time.monotonic())

    def get(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(arm joints, hand joints) when both topics spoke within max_age_s and name every joint with a finite
        value; else None (the caller's default state)."""
        with self._lock:
            latest = dict(self._latest)
        now = time.monotonic()
        out = []
        for which, names in (("arm", self.arm_names), ("hand", self.hand_names)):
            if which not in latest or now - latest[which][1] > self.max_age_s:
                return None
            q = _positions(latest[which][0], names)
            if q is None:
                return None
            out.append(q)
        return out[0], out[1]


def _positions(msg, names: Sequence[str]) -> np.ndarray | None:
    got = list(msg.name)
    try:
        q = np.array([msg.position[got.index(n)] for n in names], dtype=float)
    except (ValueError, IndexError):
        return None
    return q if np.all(np.isfinite(q)) else None
