"""Diversity of the grasps sampled for one input (the paper's dt, dr, dq).

dt: standard deviation over the samples of each translation coordinate, averaged over x, y, z, in cm.
dr: the same of each rotation-vector coordinate, the rotations taken relative to their chordal mean
    (the rotation nearest the mean matrix), in degrees.
dq: the same of each joint angle, averaged over the joints, in degrees.
Population standard deviations; a single sample has diversity 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation


@dataclass(frozen=True)
class Diversity:
    translation_cm: float
    rotation_deg: float
    joints_deg: float


def chordal_mean(rotation: np.ndarray) -> np.ndarray:
    """The rotation (3, 3) nearest in Frobenius norm to the mean of rotations (S, 3, 3)."""
    u, _, vt = np.linalg.svd(np.mean(rotation, axis=0))
    d = np.sign(np.linalg.det(u @ vt))
    return u @ np.diag([1.0, 1.0, d]) @ vt


def grasp_diversity(rotation: np.ndarray, translation: np.ndarray, joints: np.ndarray) -> Diversity:
    """Diversity of S samples: rotation (S, 3, 3), translation (S, 3) in m, joints (S, J) in rad."""
    rotation, translation, joints = (np.asarray(a, dtype=np.float64) for a in (rotation, translation, joints))
    s = len(rotation)
    if not (s == len(translation) == len(joints)) or s == 0:
        raise ValueError(f"need the same number (>= 1) of rotations, translations and joint vectors, got "
                         f"{len(rotation)}, {len(translation)} and {len(joints)}")
    relative = chordal_mean(rotation).T @ rotation
    rotvec = Rotation.from_matrix(relative).as_rotvec()
    return Diversity(translation_cm=float(100.0 * translation.std(axis=0).mean()),
                     rotation_deg=float(np.degrees(rotvec.std(axis=0).mean())),
                     joints_deg=float(np.degrees(joints.std(axis=0).mean())))
