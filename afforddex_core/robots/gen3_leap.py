"""The Gen3 6-DoF with the LEAP Hand on its flange; the mount transform is a parameter."""

from __future__ import annotations

import math

from afforddex_core.robots.description import Joint, Pose, RobotDescription
from afforddex_core.robots.gen3 import GEN3
from afforddex_core.robots.leap_hand import LEAP_RIGHT

# Default adapter: palm 3 cm off the flange, fingers along the flange's +z,
# palmar side (-z of the palm) facing the flange's +x.
DEFAULT_MOUNT = Pose.from_rpy((0.0, 0.0, 0.03), (0.0, -math.pi / 2, 0.0))


def gen3_with_leap(mount: Pose = DEFAULT_MOUNT) -> RobotDescription:
    """Arm links and joints, then a fixed `leap_mount` joint end_effector_link -> palm, then the hand."""
    mount_joint = Joint("leap_mount", "end_effector_link", LEAP_RIGHT.root, mount, "fixed")
    exclusions = LEAP_RIGHT.collision_exclusions + (("bracelet_link", "palm"), ("end_effector_link", "palm"))
    return RobotDescription(
        "gen3_leap", GEN3.root, GEN3.links + LEAP_RIGHT.links, GEN3.joints + (mount_joint,) + LEAP_RIGHT.joints,
        GEN3.sites + LEAP_RIGHT.sites, exclusions, dict(LEAP_RIGHT.aliases))


GEN3_LEAP = gen3_with_leap()
