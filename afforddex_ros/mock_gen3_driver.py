"""Mock Kinova Gen3 6-DoF: speaks ros2_control's joint_trajectory_controller interface.

Subscribes  trajectory_msgs/JointTrajectory  on /joint_trajectory_controller/joint_trajectory
Publishes   sensor_msgs/JointState           on /joint_states (rate_hz)
            afforddex_msgs/TrajectoryControllerStatus on /joint_trajectory_controller/status
A header stamp of zero starts a trajectory on receipt, a later stamp at that time.
A new valid trajectory preempts the running one from the current state; an
invalid one is rejected with a logged reason and changes nothing.
"""

from __future__ import annotations

import numpy as np
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg

from afforddex_core.control.faults import FaultClock
from afforddex_core.control.trajectory import PlannedTrajectory, TrajectoryRejected, plan_trajectory
from afforddex_core.robots.gen3 import GEN3_6DOF, GEN3_HOME
from afforddex_msgs.msg import TrajectoryControllerStatus
from afforddex_ros.conversions import time_to_s, trajectory_from_msg
from afforddex_ros.fault_params import crash_if_due, declare_faults
from afforddex_ros.guard import guarded
from afforddex_ros.node_main import run_node
from afforddex_ros.params import declare, float_list

STATUS_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


class MockGen3Driver(Node):
    def __init__(self) -> None:
        super().__init__("mock_gen3_driver")
        self.group = GEN3_6DOF
        rate = declare(self, "rate_hz", 100.0, "JointState publish and control rate (Hz)", low=1.0, high=1000.0)
        initial = declare(self, "initial_positions", float_list(GEN3_HOME), "Start joint positions (rad), joint_1..joint_6")
        command_topic = declare(self, "command_topic", "/joint_trajectory_controller/joint_trajectory",
                                "trajectory_msgs/JointTrajectory input")
        state_topic = declare(self, "state_topic", "/joint_states", "sensor_msgs/JointState output")
        status_topic = declare(self, "status_topic", "/joint_trajectory_controller/status",
                               "afforddex_msgs/TrajectoryControllerStatus output")
        self.faults = FaultClock(declare_faults(self))
        q0 = np.asarray(initial, dtype=float)
        if q0.shape != (len(self.group),) or self.group.outside_limits(q0) or not np.all(np.isfinite(q0)):
            raise ValueError(f"initial_positions must be 6 finite values within the Gen3 limits, got {list(initial)}")
        self.positions = q0
        self.velocities = np.zeros(len(self.group))
        self.active: PlannedTrajectory | None = None
        self.active_start = 0.0
        self.started = self._now()
        self.state_pub = self.create_publisher(JointState, state_topic, 10)
        self.status_pub = self.create_publisher(TrajectoryControllerStatus, status_topic, STATUS_QOS)
        self.create_subscription(JointTrajectoryMsg, command_topic, guarded(self, command_topic, self.on_trajectory), 10)
        self.timer = self.create_timer(1.0 / rate, self.on_tick)
        self._publish_status(TrajectoryControllerStatus.IDLE, "waiting for a trajectory")
        self.get_logger().info(f"mock Gen3 ready: {command_topic} -> {state_topic} at {rate:.0f} Hz")

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def on_trajectory(self, msg: JointTrajectoryMsg) -> None:
        now = self._now()
        self._advance(now)
        try:
            planned = plan_trajectory(trajectory_from_msg(msg), self.group, self.positions, self.velocities)
        except (TrajectoryRejected, ValueError) as exc:
            self.get_logger().error(f"trajectory rejected: {exc}")
            self._publish_status(TrajectoryControllerStatus.REJECTED, str(exc))
            return
        stamp = time_to_s(msg.header.stamp)
        preempted = self.active is not None
        self.active = planned
        self.active_start = stamp if stamp > 0.0 else now
        note = "preempted the running trajectory" if preempted else "accepted"
        self.get_logger().info(f"trajectory {note}: {len(msg.points)} points over {planned.duration:.3f} s")
        self._publish_status(TrajectoryControllerStatus.MOVING, note)

    def _advance(self, now: float) -> None:
        if self.active is None or self.faults.frozen(now - self.started):
            self.velocities = np.zeros(len(self.group))
            return
        t = now - self.active_start
        if t < 0.0:  # a trajectory stamped in the future: hold until then
            return
        self.positions, self.velocities = self.active.sample(t)
        if t >= self.active.duration:
            self.active = None
            self.velocities = np.zeros(len(self.group))
            self._publish_status(TrajectoryControllerStatus.DONE, "reached the final point")

    def on_tick(self) -> None:
        stamp = self.get_clock().now()
        now = stamp.nanoseconds * 1e-9
        elapsed = now - self.started
        crash_if_due(self, self.faults, elapsed)
        self._advance(now)
        if self.faults.silenced(elapsed):
            return
        msg = JointState()
        msg.header.stamp = stamp.to_msg()
        msg.name = list(self.group.names)
        msg.position = float_list(self.faults.noisy(self.positions))
        msg.velocity = float_list(self.velocities)
        self.state_pub.publish(msg)

    def _publish_status(self, state: int, reason: str) -> None:
        msg = TrajectoryControllerStatus()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.state = state
        msg.reason = reason
        msg.joint_names = list(self.group.names)
        msg.actual_positions = float_list(self.positions)
        if self.active is not None:
            msg.desired_positions = float_list(self.active.final_positions)
            msg.duration = self.active.duration
            msg.elapsed = max(0.0, self._now() - self.active_start)
        else:
            msg.desired_positions = float_list(self.positions)
        self.status_pub.publish(msg)


def main(args: list[str] | None = None) -> int:
    return run_node(MockGen3Driver, args)


if __name__ == "__main__":
    raise SystemExit(main())
