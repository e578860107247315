"""LEAP Hand (right): joint limits in motor order and the driver's conventions.

Motor order (LEAP_Hand_API): index 0-3, middle 4-7, ring 8-11, thumb 12-15;
per finger abduction, MCP flexion, PIP, DIP; thumb CMC, axial, MCP, IP.
Model convention: 0 rad = flat open hand. Driver convention (cmd_leap and the
read-back services): model angle + pi, so pi = flat.
"""

from __future__ import annotations

import math

import numpy as np

from afforddex_core.robots.joints import JointGroup, JointSpec

LEAP_OFFSET = math.pi
LEAP_MAX_VELOCITY = 8.48  # rad/s, URDF <limit velocity>

_FINGER = (("abd", -1.047, 1.047), ("mcp", -0.314, 2.23), ("pip", -0.506, 1.885), ("dip", -0.366, 2.042))
_THUMB = (("cmc", -0.349, 2.094), ("axl", -0.47, 2.443), ("mcp", -1.20, 1.90), ("ipl", -1.34, 1.88))


def _joints() -> tuple[JointSpec, ...]:
    out: list[JointSpec] = []
    for finger in ("if", "mf", "rf"):
        out += [JointSpec(f"{finger}_{n}", lo, hi, LEAP_MAX_VELOCITY) for n, lo, hi in _FINGER]
    out += [JointSpec(f"th_{n}", lo, hi, LEAP_MAX_VELOCITY) for n, lo, hi in _THUMB]
    return tuple(out)


LEAP_HAND = JointGroup(joints=_joints())


def model_to_driver(q: np.ndarray) -> np.ndarray:
    """Model angles (0 = flat) to the LEAP driver's angles (pi = flat)."""
    return np.asarray(q, dtype=float) + LEAP_OFFSET


def driver_to_model(q: np.ndarray) -> np.ndarray:
    """LEAP driver angles (pi = flat) to model angles (0 = flat)."""
    return np.asarray(q, dtype=float) - LEAP_OFFSET


def allegro_to_model(q: np.ndarray) -> np.ndarray:
    """`cmd_allegro` angles: same order and zero as the model (0 = flat)."""
    return np.asarray(q, dtype=float).copy()


def ones_to_model(x: np.ndarray) -> np.ndarray:
    """`cmd_ones` values in [-1, 1] scaled onto each joint's range."""
    x = np.asarray(x, dtype=float)
    return 0.5 * (x + 1.0) * (LEAP_HAND.upper - LEAP_HAND.lower) + LEAP_HAND.lower
