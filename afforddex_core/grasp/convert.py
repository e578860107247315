"""Grasp conversions: DexGYS's 28-D Shadow vector, and the LEAP driver's angle convention.

DexGYS `dex_grasp` = translation (3) + axis-angle (3) + 22 Shadow joints in
DexGraspNet order, with the palm as root; objects centred on their bounding
box; translation optionally normalised to [-1, 1] by 0.22 m.
"""

from __future__ import annotations

import numpy as np

from afforddex_core.geometry.rotations import axis_angle_to_matrix, matrix_to_axis_angle
from afforddex_core.robots.leap_hand import LEAP_HAND, driver_to_model, model_to_driver
from afforddex_core.robots.shadow_hand import SHADOW_JOINTS
from afforddex_core.types import DexGrasp

DEXGYS_TRANSLATION_SCALE = 0.22  # m; normalised translation = translation / scale


def to_dexgys(grasp: DexGrasp, normalised: bool = False) -> np.ndarray:
    if grasp.hand != "shadow" or grasp.joint_names != SHADOW_JOINTS.names:
        raise ValueError(f"DexGYS vectors hold Shadow grasps in DexGraspNet joint order; got hand '{grasp.hand}'")
    t = grasp.translation / DEXGYS_TRANSLATION_SCALE if normalised else grasp.translation
    return np.concatenate([t, matrix_to_axis_angle(grasp.rotation), grasp.joints])


def from_dexgys(vector, normalised: bool = False, frame: str = "object") -> DexGrasp:
    v = np.asarray(vector, dtype=float)
    if v.shape != (28,):
        raise ValueError(f"a DexGYS grasp has 28 values (3 translation, 3 axis-angle, 22 joints), got {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError("DexGYS grasp contains NaN or inf")
    t = v[:3] * DEXGYS_TRANSLATION_SCALE if normalised else v[:3]
    return DexGrasp("shadow", axis_angle_to_matrix(v[3:6]), t, v[6:], SHADOW_JOINTS.names, frame)


def leap_driver_command(grasp: DexGrasp) -> np.ndarray:
    """The 16 `cmd_leap` values (motor order, pi = flat) for a LEAP grasp."""
    if grasp.hand != "leap_right":
        raise ValueError(f"not a LEAP grasp: hand '{grasp.hand}'")
    missing = sorted(set(LEAP_HAND.names) - set(grasp.joint_names))
    if missing:
        raise ValueError(f"LEAP grasp lacks joints {missing}")
    q = np.asarray(grasp.joints)[[grasp.joint_names.index(n) for n in LEAP_HAND.names]]
    return model_to_driver(q)


def leap_from_driver(positions, rotation=np.eye(3), translation=np.zeros(3), frame: str = "world") -> DexGrasp:
    p = np.asarray(positions, dtype=float)
    if p.shape != (16,):
        raise ValueError(f"the LEAP driver reports 16 positions, got {p.shape}")
    return DexGrasp("leap_right", rotation, translation, driver_to_model(p), LEAP_HAND.names, frame)
