"""Where a hand's palm faces and where it holds things, in its root frame (for initialisation and the
direction term). Taken from the models: LEAP's fingers point along +x and curl towards -z; the
Shadow hand's fingers point along +z and curl towards -y."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GraspFrame:
    approach: np.ndarray  # unit vector from the palm towards a held object
    fingers: np.ndarray  # unit vector along the straight fingers
    centre: np.ndarray  # where a held object's centre sits, root frame (m)
    wrist: tuple[np.ndarray, np.ndarray, float]  # the wrist behind the hand: capsule (from, to, radius), root frame


FRAMES: dict[str, GraspFrame] = {
    # LEAP: the Gen3 flange sits 11.5 cm behind the finger bases (robots/gen3_leap.py), the bracelet and
    # spherical wrist (radius 3.6 cm, camera housing included in 4.5 cm) behind it
    "leap_right": GraspFrame(np.array([0.0, 0.0, -1.0]), np.array([1.0, 0.0, 0.0]), np.array([0.035, -0.02, -0.075]),
                             (np.array([-0.115, 0.0, 0.0]), np.array([-0.215, 0.0, 0.0]), 0.045)),
    "shadow": GraspFrame(np.array([0.0, -1.0, 0.0]), np.array([0.0, 0.0, 1.0]), np.array([0.0, -0.05, 0.09]),
                         (np.array([0.0, 0.0, -0.03]), np.array([0.0, 0.0, -0.13]), 0.04)),
}


def grasp_frame(hand_name: str) -> GraspFrame:
    if hand_name not in FRAMES:
        raise KeyError(f"no grasp frame for hand {hand_name!r}; known: {', '.join(FRAMES)}")
    return FRAMES[hand_name]
