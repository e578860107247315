"""The Gen3 6-DoF with the LEAP Hand on its flange; the mount transform is a parameter."""

from __future__ import annotations

import math

from afforddex_core.robots.description import Joint, Pose, RobotDescription
from afforddex_core.robots.gen3 import GEN3
from afforddex_core.robots.leap_hand import LEAP_RIGHT

# Default adapter: fingers along the flange's +z, palmar side (-z of the palm) facing the
# flange's +x. The palm frame's origin sits at the finger bases, 10.1 cm from the palm's
# wrist end, so with a 1.4 cm adapter plate the origin is 11.5 cm off the flange.
DEFAULT_MOUNT = Pose.from_rpy((0.0, 0.0, 0.115), (0.0, -math.pi / 2, 0.0))


def gen3_with_leap(mount: Pose = DEFAULT_MOUNT) -> RobotDescription:
    """Arm links and joints, then a fixed `leap_mount` joint end_effector_link -> palm, then the hand."""
    mount_joint = Joint("leap_mount", "end_effector_link", LEAP_RIGHT.root, mount, "fixed")
    # the adapter holds the palm and the thumb's base links right against the bracelet
    exclusions = LEAP_RIGHT.collision_exclusions + (("bracelet_link", "palm"), ("end_effector_link", "palm")) + tuple(
        ("bracelet_link", link) for link in ("th_mp", "th_bs", "th_px"))
    return RobotDescription(
        "gen3_leap", GEN3.root, GEN3.links + LEAP_RIGHT.links, GEN3.joints + (mount_joint,) + LEAP_RIGHT.joints,
        GEN3.sites + LEAP_RIGHT.sites, exclusions, dict(LEAP_RIGHT.aliases))


GEN3_LEAP = gen3_with_leap()
