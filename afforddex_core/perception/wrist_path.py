"""Wrist-camera poses of the Gen3: camera pose from arm forward kinematics and a mount extrinsic,
and a path of arm configurations whose camera circles an object."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from afforddex_core.perception.camera import look_at
from afforddex_core.robots.description import Pose
from afforddex_core.robots.gen3 import CAMERA_FRAMES, GEN3, GEN3_HOME
from afforddex_core.robots.kinematics import link_poses

# end_effector_link -> depth optical frame: the Vision module's camera_depth_frame (z out of the flange).
DEFAULT_CAMERA_MOUNT = Pose.from_rpy(*CAMERA_FRAMES["camera_depth_frame"]).matrix


@dataclass(frozen=True)
class WristCamera:
    """world_from_base of the arm and end_effector_from_camera of the camera."""

    base: np.ndarray = field(default_factory=lambda: np.eye(4))
    mount: np.ndarray = field(default_factory=lambda: DEFAULT_CAMERA_MOUNT.copy())

    def pose(self, q) -> np.ndarray:
        """world_from_camera for the six arm joint values q (joint_1..joint_6 or a name -> value map)."""
        return link_poses(GEN3, q, self.base)["end_effector_link"] @ self.mount


def solve_camera_pose(camera: WristCamera, target_pose: np.ndarray, seed=GEN3_HOME,
                      tolerance: float = 1e-4) -> np.ndarray:
    """Arm joints whose camera reaches `target_pose` (position and optical axis; roll is free)."""
    group = GEN3.joint_group()

    def residual(q):
        p = camera.pose(q)
        return np.concatenate([p[:3, 3] - target_pose[:3, 3], 0.2 * (p[:3, 2] - target_pose[:3, 2])])

    best = None
    seed = np.asarray(seed, float)
    starts = [seed] + [seed + d for d in np.random.default_rng(0).normal(0, 0.6, (12, 6))]
    for start in starts:
        sol = least_squares(residual, np.clip(start, group.lower, group.upper), bounds=(group.lower, group.upper))
        if best is None or sol.cost < best.cost:
            best = sol
        if np.linalg.norm(residual(best.x)[:3]) < tolerance:
            break
    err = np.linalg.norm(residual(best.x)[:3])
    if err > tolerance:
        raise ValueError(f"the wrist camera cannot reach that view: {err * 1e3:.1f} mm away")
    return best.x


def circle_views(target, radius: float, height: float, azimuths_deg) -> list[np.ndarray]:
    """Camera poses on a circle around `target` (world), at `height` above it, all looking at it."""
    t = np.asarray(target, float)
    out = []
    for a in np.radians(np.asarray(azimuths_deg, float)):
        eye = t + np.array([radius * np.cos(a), radius * np.sin(a), height])
        out.append(look_at(eye, t))
    return out
