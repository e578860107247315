"""Kinova Gen3 6-DoF: the single source of truth for its kinematics and geometry.

Figures from ros2_kortex's gen3_macro.xacro (docs/robot-kinematics.md,
section 2): origins, axes (0, 0, 1), the 2024-10 position limits (conservative
user-guide values), hardware velocity maxima, masses. Continuous joints
(1, 4, 6) carry ros2_control's +-2 pi cap. Collision: capsules between joint
origins sized to the real tubes. The Vision bracelet camera frames are fixed
links under end_effector_link.
"""

from __future__ import annotations

import math

import numpy as np

from afforddex_core.geometry.rotations import matrix_to_quat
from afforddex_core.robots.description import Geom, Joint, Link, Pose, RobotDescription, Site

TWO_PI = 2.0 * math.pi
_RGBA = (0.75, 0.75, 0.78, 1.0)


def segment_capsule(a, b, radius: float, rgba=_RGBA) -> Geom:
    """A capsule whose axis runs from point a to point b (link frame)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    d = b - a
    length = float(np.linalg.norm(d))
    z = d / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    rot = np.stack([x, np.cross(z, x), z], axis=1)
    return Geom("capsule", (radius, length / 2), Pose(tuple((a + b) / 2), tuple(matrix_to_quat(rot))), rgba)


_ARM = (  # name, parent, child, xyz, rpy, kind, limit, velocity, effort, child mass, capsule radius
    ("joint_1", "base_link", "shoulder_link", (0, 0, 0.15643), (-3.1416, 0, 0), "continuous", TWO_PI, 1.3963, 39, 1.377, 0.046),
    ("joint_2", "shoulder_link", "bicep_link", (0, 0.005375, -0.12838), (1.5708, 0, 0), "revolute", 2.24, 1.3963, 39, 1.262, 0.046),
    ("joint_3", "bicep_link", "forearm_link", (0, -0.41, 0), (3.1416, 0, 0), "revolute", 2.57, 1.3963, 39, 0.93, 0.042),
    ("joint_4", "forearm_link", "spherical_wrist_1_link", (0, 0.20843, -0.006375), (1.5708, 0, 0), "continuous", TWO_PI, 1.2218, 9, 0.6781, 0.038),
    ("joint_5", "spherical_wrist_1_link", "spherical_wrist_2_link", (0, -0.00017505, -0.10593), (-1.5708, 0, 0), "revolute", 2.09, 1.2218, 9, 0.678, 0.038),
    ("joint_6", "spherical_wrist_2_link", "bracelet_link", (0, 0.10593, -0.00017505), (1.5708, 0, 0), "continuous", TWO_PI, 1.2218, 9, 0.364, 0.036),
)
END_EFFECTOR = Pose.from_quat((0, 0, -0.061525), (0, 0, 1, 0))  # (pi, ~0, pi): 180 deg about y
CAMERA_FRAMES = {"camera_link": ((0, 0.05639, -0.00305), (math.pi, math.pi, 0)),
                 "camera_color_frame": ((0, 0.05639, -0.00305), (math.pi, math.pi, 0)),
                 "camera_depth_frame": ((0.0275, 0.066, -0.00305), (math.pi, math.pi, 0))}


def _build() -> RobotDescription:
    next_origin = {row[1]: row[3] for row in _ARM}  # each link's child-joint origin, in its own frame
    next_origin["bracelet_link"] = END_EFFECTOR.xyz
    links = [Link("base_link", 1.697, (Geom("cylinder", (0.05, 0.078), Pose((0, 0, 0.078)), _RGBA),))]
    joints = []
    for name, parent, child, xyz, rpy, kind, limit, vel, eff, mass, radius in _ARM:
        links.append(Link(child, mass, (segment_capsule((0, 0, 0), next_origin[child], radius),)))
        joints.append(Joint(name, parent, child, Pose.from_rpy(xyz, rpy), kind, (0.0, 0.0, 1.0), -limit, limit,
                            vel, eff))
    links.append(Link("end_effector_link"))
    joints.append(Joint("end_effector", "bracelet_link", "end_effector_link", END_EFFECTOR, "fixed"))
    for frame, (xyz, rpy) in CAMERA_FRAMES.items():
        links.append(Link(frame))
        joints.append(Joint(f"{frame}_joint", "end_effector_link", frame, Pose.from_rpy(xyz, rpy), "fixed"))
    sites = (Site("tool", "end_effector_link", (0.0, 0.0, 0.0)),)
    return RobotDescription("gen3_6dof", "base_link", tuple(links), tuple(joints), sites)


GEN3 = _build()
GEN3_6DOF = GEN3.joint_group()

# A folded, collision-free rest pose (rad), in the order of GEN3_6DOF.
GEN3_HOME = (0.0, 0.262, -2.269, 0.0, 0.960, 1.571)
