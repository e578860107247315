"""Robot descriptions as data, and their URDF/MJCF builders."""

from afforddex_core.robots.joints import JointGroup, JointSpec

__all__ = ["JointGroup", "JointSpec"]
