"""Node `sim_world`: the MuJoCo twin behind the mock drivers' interfaces, in real time.

Subscribes  trajectory_msgs/JointTrajectory on /joint_trajectory_controller/joint_trajectory
            sensor_msgs/JointState on cmd_leap (LEAP convention)
Publishes   /joint_states (Gen3), /joint_trajectory_controller/status, /leap_hand/joint_states
            (model convention), /afforddex/object_pose (geometry_msgs/PoseStamped)
            /camera/depth/image_raw (32FC1), /camera/depth/camera_info, /camera/depth/pose (PoseStamped,
            world_from_optical) when depth_rate_hz > 0: the wrist camera, for cloud_fusion
Services    leap_position, leap_velocity, leap_effort, leap_pos_vel, leap_pos_vel_eff
            ~/reset (std_srvs/Trigger): the arm back at initial_positions at rest, the hand open, the object at
            its start pose (a person setting the table again); a running trajectory is dropped
The arm follows accepted trajectories exactly as the mock Gen3 validates them; the hand's
position servos track cmd_leap under LEAP's torque limit; the object is simulated.
"""

from __future__ import annotations

import time

import numpy as np
from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image, JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg

from afforddex_core.arm.arm_model import DEFAULT_BASE_XYZ_RPY, ArmModel
from afforddex_core.control.trajectory import PlannedTrajectory, TrajectoryRejected, plan_trajectory
from afforddex_core.perception.camera import Intrinsics
from afforddex_core.perception.ros_formats import matrix_to_pose
from afforddex_core.robots.gen3 import GEN3_HOME
from afforddex_core.robots.leap_hand import LEAP_EFFORT, driver_to_model, model_to_driver
from afforddex_core.sim.objects import SimObject
from afforddex_core.sim.twin import Twin
from afforddex_core.sim.twin_scene import TwinScene
from afforddex_msgs.msg import TrajectoryControllerStatus
from afforddex_msgs.srv import LeapEffort, LeapPosition, LeapPosVel, LeapPosVelEff, LeapVelocity
from afforddex_ros.conversions import time_to_s, trajectory_from_msg
from afforddex_ros.guard import guarded
from afforddex_ros.node_main import run_node
from afforddex_ros.params import declare, declare_pose, float_list

STATUS_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
_MAX_CATCH_UP_S = 0.1  # never simulate more than this in one tick (a stalled process resumes, not races)


class SimWorld(Node):
    def __init__(self) -> None:
        super().__init__("sim_world")
        rate = declare(self, "rate_hz", 100.0, "Control and publish rate (Hz)", low=10.0, high=500.0)
        base = declare_pose(self, "base_pose", DEFAULT_BASE_XYZ_RPY, "Arm base in the world: x y z roll pitch yaw")
        kind = declare(self, "object_kind", "cylinder", "cylinder | box | mug | none")
        size = declare(self, "object_size", [0.04, 0.08], "cylinder/mug: radius, half height; box: half extents (m)")
        xy = declare(self, "object_xy", [0.0, 0.0], "Object position on the table (m)")
        mass = declare(self, "object_mass", 0.15, "Object mass (kg)", low=0.001, high=5.0)
        initial = declare(self, "initial_positions", float_list(GEN3_HOME), "Arm start joints (rad)")
        self.current_limit = declare(self, "current_limit_ma", 350.0, "LEAP current at full torque (mA), for effort",
                                     low=0.0, high=2000.0)
        depth_rate = declare(self, "depth_rate_hz", 0.0, "Wrist depth frames per second (0 = off)", low=0.0, high=30.0)
        obj = None if kind == "none" else SimObject(kind, tuple(size), tuple(xy), mass=mass)
        arm = ArmModel(base=base)
        intrinsics = Intrinsics.default() if depth_rate > 0 else None
        self.twin = Twin(TwinScene(obj, arm, wrist_camera=intrinsics), np.asarray(initial, dtype=float))
        self.camera = None
        if depth_rate > 0:
            from afforddex_core.sim.wrist_camera import WristDepthCamera

            self.camera = WristDepthCamera(self.twin, intrinsics)
            self.depth_pub = self.create_publisher(Image, "/camera/depth/image_raw", 5)
            self.info_pub = self.create_publisher(CameraInfo, "/camera/depth/camera_info", 5)
            self.pose_pub = self.create_publisher(PoseStamped, "/camera/depth/pose", 5)
            self.create_timer(1.0 / depth_rate, self.on_depth)
        self.group = arm.arm
        self.hand_group = arm.hand
        self.hand_target = np.zeros(len(self.hand_group))
        self.active: PlannedTrajectory | None = None
        self.active_start = 0.0
        self.hold = np.asarray(initial, dtype=float)
        self.started_wall = time.monotonic()
        self._last_report = 0.0
        self.state_pub = self.create_publisher(JointState, "/joint_states", 10)
        self.hand_pub = self.create_publisher(JointState, "/leap_hand/joint_states", 10)
        self.status_pub = self.create_publisher(TrajectoryControllerStatus, "/joint_trajectory_controller/status",
                                                STATUS_QOS)
        self.object_pub = self.create_publisher(PoseStamped, "/afforddex/object_pose", 10)
        self.create_subscription(JointTrajectoryMsg, "/joint_trajectory_controller/joint_trajectory",
                                 guarded(self, "joint_trajectory", self.on_trajectory), 10)
        self.create_subscription(JointState, "cmd_leap", guarded(self, "cmd_leap", self.on_cmd_leap), 10)
        for srv, name in ((LeapPosition, "leap_position"), (LeapVelocity, "leap_velocity"), (LeapEffort, "leap_effort"),
                          (LeapPosVel, "leap_pos_vel"), (LeapPosVelEff, "leap_pos_vel_eff")):
            self.create_service(srv, name, self.on_leap_read)
        self.initial = np.asarray(initial, dtype=float)
        self.create_service(Trigger, "~/reset", self.on_reset)
        self.create_timer(1.0 / rate, self.on_tick)
        self._publish_status(TrajectoryControllerStatus.IDLE, "waiting for a trajectory")
        self.get_logger().info(f"sim_world ready: MuJoCo twin with {kind} object at {list(xy)}, {rate:.0f} Hz")

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    # ---- commands -----------------------------------------------------------------------------
    def on_trajectory(self, msg: JointTrajectoryMsg) -> None:
        state = self.twin.state()
        try:
            planned = plan_trajectory(trajectory_from_msg(msg), self.group, state.arm_q, state.arm_qd)
        except (TrajectoryRejected, ValueError) as exc:
            self.get_logger().error(f"trajectory rejected: {exc}")
            self._publish_status(TrajectoryControllerStatus.REJECTED, str(exc))
            return
        preempted = self.active is not None
        stamp = time_to_s(msg.header.stamp)
        self.active, self.active_start = planned, stamp if stamp > 0.0 else self._now()
        note = "preempted the running trajectory" if preempted else "accepted"
        self.get_logger().info(f"trajectory {note}: {len(msg.points)} points over {planned.duration:.3f} s")
        self._publish_status(TrajectoryControllerStatus.MOVING, note)

    def on_cmd_leap(self, msg: JointState) -> None:
        values = np.asarray(msg.position, dtype=float)
        if values.shape != (16,) or not np.all(np.isfinite(values)):
            self.get_logger().error(f"cmd_leap: expected 16 finite positions in motor order, got {values.size}; ignored")
            return
        self.hand_target = np.clip(driver_to_model(values), self.hand_group.lower, self.hand_group.upper)

    def on_reset(self, _req, res):
        """Runs between ticks (one thread), so the scene never changes under a step."""
        dropped = self.active is not None
        self.twin.reset_scene(self.initial, np.zeros(len(self.hand_group)))
        self.active, self.hold, self.hand_target = None, self.initial.copy(), np.zeros(len(self.hand_group))
        self._publish_states()
        note = "twin reset: arm at its initial positions, hand open, object at its start pose" + (
            " (the running trajectory was dropped)" if dropped else "")
        self._publish_status(TrajectoryControllerStatus.IDLE, note)
        self.get_logger().info(note)
        res.success, res.message = True, note
        return res

    # ---- the loop -----------------------------------------------------------------------------
    def on_tick(self) -> None:
        now = self._now()
        target = self.hold
        if self.active is not None:
            t = now - self.active_start
            if t >= 0.0:
                target, _ = self.active.sample(t)
                if t >= self.active.duration:
                    self.hold = self.active.final_positions
                    self.active = None
                    self._publish_status(TrajectoryControllerStatus.DONE, "reached the final point")
        self.twin.set_targets(target, self.hand_target)
        behind = (time.monotonic() - self.started_wall) - self.twin.data.time
        if behind > 0:
            self.twin.step(min(behind, _MAX_CATCH_UP_S))
        if behind > _MAX_CATCH_UP_S:  # drop the backlog instead of racing
            self.started_wall += behind - _MAX_CATCH_UP_S
        self._publish_states()
        if self.twin.data.time - self._last_report >= 10.0:
            self._last_report = self.twin.data.time
            self.get_logger().info(f"simulated {self.twin.data.time:.0f} s; stepping runs at "
                                   f"{self.twin.real_time_factor:.1f}x real time")

    def _publish_states(self) -> None:
        state = self.twin.state()
        stamp = self.get_clock().now().to_msg()
        arm = JointState(name=list(self.group.names), position=float_list(state.arm_q), velocity=float_list(state.arm_qd))
        arm.header.stamp = stamp
        self.state_pub.publish(arm)
        hand = JointState(name=list(self.hand_group.names), position=float_list(state.hand_q),
                          velocity=float_list(state.hand_qd), effort=float_list(self._effort()))
        hand.header.stamp = stamp
        self.hand_pub.publish(hand)
        if state.object_pose is not None:
            pose = PoseStamped()
            pose.header.stamp, pose.header.frame_id = stamp, "world"
            p, q = state.object_pose[:3], state.object_pose[3:]
            pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = (float(v) for v in p)
            o = pose.pose.orientation
            o.w, o.x, o.y, o.z = (float(v) for v in q)
            self.object_pub.publish(pose)

    def on_depth(self) -> None:
        """A wrist depth frame (32FC1, metres), its CameraInfo and the camera's world pose, one stamp."""
        frame = self.camera.render()
        stamp = self.get_clock().now().to_msg()
        k = frame.intrinsics
        image = Image(height=k.height, width=k.width, encoding="32FC1", is_bigendian=0, step=4 * k.width,
                      data=frame.depth.astype("<f4").tobytes())
        image.header.stamp, image.header.frame_id = stamp, "camera_depth_optical_frame"
        info = CameraInfo(height=k.height, width=k.width, distortion_model="plumb_bob", d=[0.0] * 5,
                          k=[k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0],
                          p=[k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0])
        info.header = image.header
        pose = PoseStamped()
        pose.header.stamp, pose.header.frame_id = stamp, "world"
        (x, y, z), (qx, qy, qz, qw) = matrix_to_pose(frame.pose)
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = x, y, z
        o = pose.pose.orientation
        o.x, o.y, o.z, o.w = qx, qy, qz, qw
        self.depth_pub.publish(image)
        self.info_pub.publish(info)
        self.pose_pub.publish(pose)

    def _effort(self) -> np.ndarray:
        """Servo current (mA) from the simulated actuator torque."""
        return self.current_limit * self.twin.hand_torques() / LEAP_EFFORT

    def on_leap_read(self, _req, res):
        state = self.twin.state()
        if hasattr(res, "position"):
            res.position = float_list(model_to_driver(state.hand_q))
        if hasattr(res, "velocity"):
            res.velocity = float_list(state.hand_qd)
        if hasattr(res, "effort"):
            res.effort = float_list(self._effort())
        return res

    def _publish_status(self, state: int, reason: str) -> None:
        msg = TrajectoryControllerStatus(state=state, reason=reason, joint_names=list(self.group.names))
        msg.header.stamp = self.get_clock().now().to_msg()
        arm = self.twin.state().arm_q
        msg.actual_positions = float_list(arm)
        if self.active is not None:
            msg.desired_positions = float_list(self.active.final_positions)
            msg.duration = self.active.duration
            msg.elapsed = max(0.0, self._now() - self.active_start)
        else:
            msg.desired_positions = float_list(arm)
        self.status_pub.publish(msg)


def main(args: list[str] | None = None) -> int:
    return run_node(SimWorld, args)
