"""The Gen3 + LEAP arm as the planner sees it: base pose, mount, palm forward kinematics."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from afforddex_core.geometry.rotations import xyz_rpy_to_matrix
from afforddex_core.robots.description import Pose, RobotDescription
from afforddex_core.robots.gen3 import GEN3, GEN3_6DOF, GEN3_HOME
from afforddex_core.robots.gen3_leap import DEFAULT_MOUNT, gen3_with_leap
from afforddex_core.robots.joints import JointGroup
from afforddex_core.robots.kinematics import link_poses, link_poses_batch
from afforddex_core.robots.leap_hand import LEAP_HAND, LEAP_RIGHT

# Where the demo and the twin put the arm base: 55 cm behind the object, on the table top.
DEFAULT_BASE_XYZ_RPY: tuple[float, ...] = (-0.55, 0.0, 0.0, 0.0, 0.0, 0.0)  # m, rad: the nodes' base_pose

DEFAULT_BASE = xyz_rpy_to_matrix(DEFAULT_BASE_XYZ_RPY)


@dataclass(frozen=True)
class ArmModel:
    """world_from_base, end_effector_link -> palm mount, and the joint groups."""

    base: np.ndarray = field(default_factory=lambda: DEFAULT_BASE.copy())
    mount: Pose = DEFAULT_MOUNT
    arm: JointGroup = GEN3_6DOF
    hand: JointGroup = LEAP_HAND
    home: tuple[float, ...] = GEN3_HOME

    @cached_property
    def description(self) -> RobotDescription:
        return gen3_with_leap(self.mount)

    @cached_property
    def palm_from_tool(self) -> np.ndarray:
        return self.mount.matrix

    def tool_target(self, world_from_palm: np.ndarray) -> np.ndarray:
        """base_from_end_effector that puts the palm at `world_from_palm`."""
        return np.linalg.inv(self.base) @ world_from_palm @ np.linalg.inv(self.palm_from_tool)

    def palm_pose(self, q_arm: np.ndarray) -> np.ndarray:
        """world_from_palm for the six arm joints."""
        poses = link_poses(GEN3, np.asarray(q_arm, dtype=float), base=self.base)
        return poses["end_effector_link"] @ self.palm_from_tool

    def link_poses(self, q_arm: np.ndarray, q_hand: np.ndarray) -> dict[str, np.ndarray]:
        """World poses of every link of arm and hand."""
        q = np.concatenate([np.asarray(q_arm, dtype=float), np.asarray(q_hand, dtype=float)])
        return link_poses(self.description, q, base=self.base)

    def link_poses_batch(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """World poses (K, 4, 4) of every link for K configurations q (K, 6 arm + 16 hand joints)."""
        return link_poses_batch(self.description, q, base=self.base)

    @property
    def hand_root(self) -> str:
        return LEAP_RIGHT.root
