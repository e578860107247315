"""Node `robot_description`: what RViz and robot_state_publisher need of the robot.

Publishes  /robot_description (std_msgs/String, transient local: the Gen3 + LEAP URDF with a `world` root
           at the arm's base pose) and /afforddex/robot_joint_states (sensor_msgs/JointState: the arm's and
           the hand's latest states merged under the URDF's joint names, at `rate_hz`), which
           robot_state_publisher turns into TF (see launch/afforddex.launch.py).
Subscribes the arm's /joint_states and the hand's /leap_hand/joint_states (model convention).
"""

from __future__ import annotations

import numpy as np
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from afforddex_core.arm.arm_model import DEFAULT_BASE_XYZ_RPY
from afforddex_core.robots.description import Pose
from afforddex_core.robots.gen3_leap import GEN3_LEAP
from afforddex_core.robots.urdf import to_urdf
from afforddex_ros.guard import guarded
from afforddex_ros.node_main import run_node
from afforddex_ros.params import declare

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def robot_urdf(base_pose: list[float]) -> str:
    """The Gen3 + LEAP URDF placed in the world at base_pose (x y z roll pitch yaw)."""
    return to_urdf(GEN3_LEAP, Pose.from_rpy(base_pose[:3], base_pose[3:]))


class RobotDescriptionNode(Node):
    def __init__(self) -> None:
        super().__init__("robot_description")
        base = declare(self, "base_pose", list(DEFAULT_BASE_XYZ_RPY),
                       "world_from_base of the arm: x y z roll pitch yaw (m, rad)")
        if len(base) != 6 or not np.all(np.isfinite(base)):
            raise ValueError(f"base_pose needs 6 finite values, got {base}")
        arm = declare(self, "arm_state_topic", "/joint_states", "The arm driver's JointState")
        hand = declare(self, "hand_state_topic", "/leap_hand/joint_states", "The hand driver's JointState")
        out = declare(self, "joint_states_topic", "/afforddex/robot_joint_states", "Merged JointState output")
        rate = declare(self, "rate_hz", 50.0, "Merged state rate (Hz)", low=1.0, high=500.0)
        self.names = [j.name for j in GEN3_LEAP.actuated_joints]
        self.latest: dict[str, float] = {}
        self.create_publisher(String, "/robot_description", LATCHED).publish(String(data=robot_urdf(base)))
        self.pub = self.create_publisher(JointState, out, 10)
        self.create_subscription(JointState, arm, guarded(self, arm, self._on_state), 10)
        self.create_subscription(JointState, hand, guarded(self, hand, self._on_state), 10)
        self.create_timer(1.0 / rate, self._publish)
        self.get_logger().info(f"robot_description ready: /robot_description ({GEN3_LEAP.name}), merged states on {out}")

    def _on_state(self, msg: JointState) -> None:
        if len(msg.name) != len(msg.position):
            raise ValueError(f"{len(msg.name)} names but {len(msg.position)} positions")
        known = set(self.names)
        self.latest.update({n: float(p) for n, p in zip(msg.name, msg.position, strict=True)
                            if n in known and np.isfinite(p)})

    def _publish(self) -> None:
        if len(self.latest) < len(self.names):
            return  # robot_state_publisher needs every joint: wait for both drivers
        msg = JointState(name=list(self.names), position=[self.latest[n] for n in self.names])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.pub.publish(msg)


def main(args: list[str] | None = None) -> int:
    return run_node(RobotDescriptionNode, args)
