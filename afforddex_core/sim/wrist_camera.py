"""Wrist depth frames from the twin: the Gen3's depth camera rendered by MuJoCo (headless EGL by
default, see afforddex_core/__init__.py; MUJOCO_GL=osmesa where EGL is missing).

The camera rides on end_effector_link at the perception module's mount (camera_depth_frame,
optical: z forward, y down); frames come out as perception CameraFrames, ready for fusion.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from afforddex_core.perception.camera import CameraFrame, Intrinsics
from afforddex_core.perception.wrist_path import DEFAULT_CAMERA_MOUNT
from afforddex_core.robots.kinematics import link_poses
from afforddex_core.sim.twin import Twin

CAMERA = "wrist_depth"
_OPTICAL_TO_MUJOCO = np.diag([1.0, -1.0, -1.0])  # MuJoCo cameras look along -z with +y up


def add_wrist_camera(spec: mujoco.MjSpec, intrinsics: Intrinsics, mount: np.ndarray = DEFAULT_CAMERA_MOUNT) -> None:
    from afforddex_core.geometry.rotations import matrix_to_quat

    body = spec.body("end_effector_link")
    rot = mount[:3, :3] @ _OPTICAL_TO_MUJOCO
    fovy = math.degrees(2.0 * math.atan(intrinsics.height / (2.0 * intrinsics.fy)))
    body.add_camera(name=CAMERA, pos=mount[:3, 3], quat=matrix_to_quat(rot), fovy=fovy)


class WristDepthCamera:
    """Renders depth (m, 0 = nothing) seen by the twin's wrist camera, with its world pose."""

    def __init__(self, twin: Twin, intrinsics: Intrinsics = Intrinsics.default(),
                 mount: np.ndarray = DEFAULT_CAMERA_MOUNT) -> None:
        if twin.model.camera(CAMERA).id < 0:
            raise ValueError("the twin was built without a wrist camera (TwinScene(wrist_camera=...))")
        self.twin, self.intrinsics, self.mount = twin, intrinsics, mount
        self.renderer = mujoco.Renderer(twin.model, intrinsics.height, intrinsics.width)
        self.renderer.enable_depth_rendering()

    def pose(self) -> np.ndarray:
        """world_from_camera (optical) from the twin's arm joints."""
        from afforddex_core.robots.gen3 import GEN3

        arm = self.twin.scene.arm
        return link_poses(GEN3, self.twin.state().arm_q, arm.base)["end_effector_link"] @ self.mount

    def render(self, stamp: float = 0.0) -> CameraFrame:
        self.renderer.update_scene(self.twin.data, camera=CAMERA)
        depth = np.asarray(self.renderer.render(), dtype=np.float32).copy()
        far = float(self.twin.model.stat.extent * self.twin.model.vis.map.zfar)
        depth[(depth <= 0) | (depth >= 0.99 * far) | ~np.isfinite(depth)] = 0.0
        return CameraFrame(depth=depth, intrinsics=self.intrinsics, pose=self.pose(), stamp=stamp, frame_id="camera")

    def close(self) -> None:
        self.renderer.close()
