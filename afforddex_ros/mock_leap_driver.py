"""Mock LEAP Hand: speaks the LEAP hand ROS 2 node's interface.

Subscribes  sensor_msgs/JointState on cmd_leap (radians, LEAP convention: pi = flat),
            cmd_allegro (0 = flat) and cmd_ones ([-1, 1] over each joint's range),
            16 positions in motor order (names, when given, must be the hand's).
Services    leap_position, leap_velocity, leap_effort, leap_pos_vel, leap_pos_vel_eff
            (empty request -> float64[] in motor order; positions in LEAP convention).
Publishes   sensor_msgs/JointState with joint names, model convention (0 = flat),
            on /leap_hand/joint_states, for robot_state_publisher and the dispatcher.
Joints move toward the (limit-clamped) target with a first-order response.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState

from afforddex_core.control.faults import FaultClock
from afforddex_core.control.first_order import FirstOrderJoints
from afforddex_core.robots.leap_hand import LEAP_HAND, allegro_to_model, driver_to_model, model_to_driver, ones_to_model
from afforddex_msgs.srv import LeapEffort, LeapPosition, LeapPosVel, LeapPosVelEff, LeapVelocity
from afforddex_ros.fault_params import crash_if_due, declare_faults
from afforddex_ros.guard import guarded
from afforddex_ros.node_main import run_node
from afforddex_ros.params import declare, float_list


class MockLeapDriver(Node):
    def __init__(self) -> None:
        super().__init__("mock_leap_driver")
        self.group = LEAP_HAND
        rate = declare(self, "rate_hz", 100.0, "Simulation and JointState publish rate (Hz)", low=1.0, high=1000.0)
        tau = declare(self, "time_constant_s", 0.05, "First-order response time constant (s)", low=1e-3, high=10.0)
        initial = declare(self, "initial_positions", [0.0] * 16, "Start positions (rad, model convention, motor order)")
        self.current_limit = declare(self, "current_limit_ma", 350.0, "Servo current limit reported as effort (mA)",
                                     low=0.0, high=2000.0)
        self.current_per_rad = declare(self, "current_per_rad_ma", 800.0,
                                       "Effort per radian of position error (mA/rad)", low=0.0, high=1e5)
        state_topic = declare(self, "state_topic", "/leap_hand/joint_states", "JointState output (model convention)")
        self.faults = FaultClock(declare_faults(self))
        q0 = np.asarray(initial, dtype=float)
        if q0.shape != (16,) or not np.all(np.isfinite(q0)):
            raise ValueError(f"initial_positions must be 16 finite values, got {list(initial)}")
        self.hand = FirstOrderJoints(self.group, tau, q0)
        self.started = self._now()
        self.last_tick = self.started
        self.state_pub = self.create_publisher(JointState, state_topic, 10)
        self.create_subscription(JointState, "cmd_leap", guarded(self, "cmd_leap", self._command_handler("cmd_leap", driver_to_model)), 10)
        self.create_subscription(JointState, "cmd_allegro", guarded(self, "cmd_allegro", self._command_handler("cmd_allegro", allegro_to_model)), 10)
        self.create_subscription(JointState, "cmd_ones", guarded(self, "cmd_ones", self._command_handler("cmd_ones", ones_to_model)), 10)
        self.create_service(LeapPosition, "leap_position", self.on_position)
        self.create_service(LeapVelocity, "leap_velocity", self.on_velocity)
        self.create_service(LeapEffort, "leap_effort", self.on_effort)
        self.create_service(LeapPosVel, "leap_pos_vel", self.on_pos_vel)
        self.create_service(LeapPosVelEff, "leap_pos_vel_eff", self.on_pos_vel_eff)
        self.create_timer(1.0 / rate, self.on_tick)
        self.get_logger().info(f"mock LEAP hand ready: cmd_leap -> {state_topic}, tau {tau:.3f} s")

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _command_handler(self, topic: str, to_model: Callable[[np.ndarray], np.ndarray]):
        def handle(msg: JointState) -> None:
            values = np.asarray(msg.position, dtype=float)
            if values.shape != (16,):
                self.get_logger().error(f"{topic}: expected 16 positions in motor order, got {values.size}; ignored")
                return
            if msg.name:
                if sorted(msg.name) != sorted(self.group.names) or len(msg.name) != 16:
                    self.get_logger().error(f"{topic}: joint names {list(msg.name)} are not this hand's "
                                            f"{list(self.group.names)}; ignored")
                    return
                values = values[[list(msg.name).index(n) for n in self.group.names]]
            bad = ~np.isfinite(values)
            if bad.any():
                names = [self.group.names[i] for i in np.flatnonzero(bad)]
                self.get_logger().warning(f"{topic}: NaN/inf for {names}; those joints keep their target")
            clamped = self.hand.set_target(to_model(values))
            if clamped:
                self.get_logger().warning(f"{topic}: clamped {clamped} to the joint limits")
        return handle

    def on_tick(self) -> None:
        stamp = self.get_clock().now()
        now = stamp.nanoseconds * 1e-9
        elapsed = now - self.started
        crash_if_due(self, self.faults, elapsed)
        if not self.faults.frozen(elapsed):
            self.hand.step(now - self.last_tick)
        else:
            self.hand.velocities = np.zeros(16)
        self.last_tick = now
        if self.faults.silenced(elapsed):
            return
        msg = JointState()
        msg.header.stamp = stamp.to_msg()
        msg.name = list(self.group.names)
        msg.position = float_list(self.faults.noisy(self.hand.positions))
        msg.velocity = float_list(self.hand.velocities)
        msg.effort = float_list(self._effort())
        self.state_pub.publish(msg)

    def _effort(self) -> np.ndarray:
        error = self.hand.target - self.hand.positions
        return np.clip(self.current_per_rad * error, -self.current_limit, self.current_limit)

    def _driver_positions(self) -> list[float]:
        return float_list(model_to_driver(self.faults.noisy(self.hand.positions)))

    def on_position(self, _req, res):
        res.position = self._driver_positions()
        return res

    def on_velocity(self, _req, res):
        res.velocity = float_list(self.hand.velocities)
        return res

    def on_effort(self, _req, res):
        res.effort = float_list(self._effort())
        return res

    def on_pos_vel(self, _req, res):
        res.position, res.velocity = self._driver_positions(), float_list(self.hand.velocities)
        return res

    def on_pos_vel_eff(self, _req, res):
        res.position, res.velocity = self._driver_positions(), float_list(self.hand.velocities)
        res.effort = float_list(self._effort())
        return res


def main(args: list[str] | None = None) -> int:
    return run_node(MockLeapDriver, args)


if __name__ == "__main__":
    raise SystemExit(main())
