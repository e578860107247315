"""Kinova Gen3 6-DoF joint limits (ros2_kortex gen3_macro.xacro, 2024-10 values).

Position limits are the conservative user-guide values; continuous joints
(1, 4, 6) get ros2_control's +-2 pi cap. Velocities are the hardware maxima.
"""

from __future__ import annotations

import math

from afforddex_core.robots.joints import JointGroup, JointSpec

TWO_PI = 2.0 * math.pi

GEN3_6DOF = JointGroup(
    joints=(
        JointSpec("joint_1", -TWO_PI, TWO_PI, 1.3963, continuous=True),
        JointSpec("joint_2", -2.24, 2.24, 1.3963),
        JointSpec("joint_3", -2.57, 2.57, 1.3963),
        JointSpec("joint_4", -TWO_PI, TWO_PI, 1.2218, continuous=True),
        JointSpec("joint_5", -2.09, 2.09, 1.2218),
        JointSpec("joint_6", -TWO_PI, TWO_PI, 1.2218, continuous=True),
    )
)

# A folded, collision-free rest pose (rad), in the order of GEN3_6DOF.
GEN3_HOME = (0.0, 0.262, -2.269, 0.0, 0.960, 1.571)
