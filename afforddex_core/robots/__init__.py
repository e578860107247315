"""Robot descriptions as data."""

from afforddex_core.robots.gen3 import GEN3_6DOF, GEN3_HOME
from afforddex_core.robots.joints import JointGroup, JointSpec
from afforddex_core.robots.leap_hand import LEAP_HAND

__all__ = ["GEN3_6DOF", "GEN3_HOME", "LEAP_HAND", "JointGroup", "JointSpec"]
