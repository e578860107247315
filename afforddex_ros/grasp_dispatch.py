"""Node `grasp_dispatch`: the ExecuteGrasp action.

Plans the grasp motion (IK, timing, collision with the table and the latest scene cloud),
sends the arm's JointTrajectory to the Gen3 controller and streams cmd_leap (LEAP
convention) at a steady rate, watches /joint_states and the hand's states, and aborts
when a driver is silent for 0.5 s, tracking error exceeds its tolerance, or planning
fails (before anything moves). Cancel holds the arm where it is. After an abort for the
arm driver's silence nothing is sent until it speaks again; then the arm is held, so a
driver that was stalled, not dead, does not go on with the aborted motion.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import replace

import numpy as np
from geometry_msgs.msg import PoseStamped
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState, PointCloud2
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from afforddex_core.arm.arm_model import DEFAULT_BASE_XYZ_RPY, ArmModel
from afforddex_core.arm.collision import CollisionWorld, Table
from afforddex_core.arm.grasp_plan import PHASES, GraspMotion, GraspPlanner, PlanError, PlanOptions
from afforddex_core.arm.monitor import ExecutionMonitor, MonitorConfig
from afforddex_core.robots.leap_hand import model_to_driver
from afforddex_msgs.action import ExecuteGrasp
from afforddex_ros.action_client import ThreadSafeActionClient
from afforddex_ros.conversions import named_joint_values, s_to_duration, time_to_s
from afforddex_ros.grasp_msgs import GraspMessageError, goal_from_msg
from afforddex_ros.node_main import run_node
from afforddex_ros.params import declare, declare_pose, float_list
from afforddex_ros.pointcloud import from_pointcloud2

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
_LIFT_SETTLE_S = 1.0
MAX_LIFT_M = 0.5  # the largest lift a goal may ask for (m)
_STOP_S = 0.08  # the first stop's braking time (s); a refused stop is sent again with twice the time
_STOP_TRIES = 3
_STOP_MARGIN_S = 0.3  # how long past a stop's end the arm may take to report rest (s)
_REST_VELOCITY = 0.01  # rad/s: below it a reported arm is at rest


def _at_rest(msg) -> bool:
    return len(msg.velocity) > 0 and float(np.max(np.abs(np.asarray(msg.velocity)))) < _REST_VELOCITY


class _Latest:
    """The latest message of a topic with its arrival time (thread-safe)."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.msg = None
        self.received: float | None = None

    def set(self, msg, now: float) -> None:
        with self.lock:
            self.msg, self.received = msg, now

    def get(self):
        with self.lock:
            return self.msg, self.received


class GraspDispatch(Node):
    def __init__(self) -> None:
        super().__init__("grasp_dispatch")
        base = declare_pose(self, "base_pose", DEFAULT_BASE_XYZ_RPY, "Arm base in the world: x y z roll pitch yaw")
        self.world_frame = declare(self, "world_frame", "world", "Frame of grasps, clouds and the base pose")
        self.rate = declare(self, "rate_hz", 50.0, "Hand command and monitoring rate (Hz)", low=5.0, high=500.0)
        self.lead_s = declare(self, "start_lead_s", 0.3, "Delay between sending and the motion's start (s)",
                              low=0.05, high=5.0)
        self.sample_s = declare(self, "trajectory_sample_s", 0.1, "Spacing of the sent trajectory points (s)",
                                low=0.01, high=1.0)
        table_z = declare(self, "table_top_z", 0.0, "Height of the table top in the world (m)")
        self.state_wait_s = declare(self, "state_wait_s", 5.0, "How long a goal waits for the first driver states (s)",
                                    low=0.0, high=60.0)
        options = PlanOptions(
            approach_distance=declare(self, "approach_distance", 0.10, "Pre-grasp back-off (m)", low=0.0, high=0.5),
            lift_height=declare(self, "lift_height", 0.10, "Default lift (m)", low=0.0, high=0.5),
            velocity_scale=declare(self, "velocity_scale", 0.5, "Fraction of the joint velocity limits",
                                   low=0.01, high=1.0),
        )
        self.monitor_config = MonitorConfig(
            tracking_tolerance=declare(self, "tracking_tolerance", 0.15, "Arm tracking error that aborts (rad)",
                                       low=0.001, high=3.0),
            silence_timeout=declare(self, "silence_timeout_s", 0.5, "Driver silence that aborts (s)", low=0.05, high=10.0),
        )
        arm_cmd = declare(self, "arm_command_topic", "/joint_trajectory_controller/joint_trajectory",
                          "Gen3 controller JointTrajectory input")
        arm_state = declare(self, "arm_state_topic", "/joint_states", "Gen3 JointState")
        hand_cmd = declare(self, "hand_command_topic", "cmd_leap", "LEAP command (LEAP convention)")
        hand_state = declare(self, "hand_state_topic", "/leap_hand/joint_states", "LEAP JointState (model convention)")
        cloud = declare(self, "scene_cloud_topic", "/afforddex/scene_cloud", "Scene cloud for collision checks")
        obj = declare(self, "object_pose_topic", "/afforddex/object_pose", "Object pose for judging the lift (twin)")
        self.arm = ArmModel(base=base)
        self.planner = GraspPlanner(self.arm, options=options)
        self.table = Table(top_z=table_z)
        self.lift_default = options.lift_height
        self.group = ReentrantCallbackGroup()
        self.arm_state, self.hand_state, self.cloud, self.object = _Latest(), _Latest(), _Latest(), _Latest()
        self.create_subscription(JointState, arm_state, self._on_arm_state, 10, callback_group=self.group)
        self.create_subscription(JointState, hand_state, lambda m: self.hand_state.set(m, self._now()), 10,
                                 callback_group=self.group)
        self.create_subscription(PointCloud2, cloud, lambda m: self.cloud.set(m, self._now()), LATCHED,
                                 callback_group=self.group)
        self.create_subscription(PoseStamped, obj, lambda m: self.object.set(m, self._now()), 10,
                                 callback_group=self.group)
        self.arm_pub = self.create_publisher(JointTrajectory, arm_cmd, 10)
        self.follow = None
        if declare(self, "use_follow_joint_trajectory", False,
                   "Send the arm motion as a control_msgs FollowJointTrajectory goal instead of the topic"):
            self.follow = self._follow_client(declare(
                self, "follow_joint_trajectory_action", "/joint_trajectory_controller/follow_joint_trajectory",
                "FollowJointTrajectory action of the Gen3 controller"))
        self.hand_pub = self.create_publisher(JointState, hand_cmd, 10)
        self._busy = threading.Lock()
        self._stopping = threading.Event()  # set by on_stop_signal
        self._stop_sent = (0.0, _STOP_S)
        self._hold_on_return = threading.Event()  # set by a silence abort: a driver that was only stalled is stopped
        self.server = ActionServer(self, ExecuteGrasp, "/afforddex/execute_grasp", self.execute,
                                   goal_callback=self.on_goal, cancel_callback=self.on_cancel,
                                   callback_group=self.group)
        self.get_logger().info(f"grasp_dispatch ready: /afforddex/execute_grasp -> {arm_cmd} + {hand_cmd}")

    def on_stop_signal(self) -> None:
        """Stopped (Ctrl-C, SIGTERM) while a goal moves the arm: hold it where it is before the node goes; the
        controller would otherwise run the rest of the trajectory it was sent, with no one watching it."""
        self._stopping.set()  # the goal's loop sends nothing more, and no new goal is taken
        if not self._busy.locked():
            return
        self.get_logger().warning("stopping with a grasp under way: holding the arm where it is")
        self._hold_arm()
        if self.follow is not None:  # sent as a FollowJointTrajectory goal: no ack to wait for, so give DDS a moment
            time.sleep(0.5)
        elif not self.arm_pub.wait_for_all_acked(Duration(seconds=1.0)):
            self.get_logger().error("the arm's stop trajectory was not acknowledged within 1 s")

    def destroy_node(self) -> None:
        """Also take down the action server: rclpy leaves it answering goals after the node is gone."""
        self.server.destroy()
        super().destroy_node()

    def _now(self) -> float:
        return time.monotonic()

    def _on_arm_state(self, msg: JointState) -> None:
        self.arm_state.set(msg, self._now())
        # after an abort for this driver's silence nothing was sent to it; a driver that was only stalled
        # would now run the trajectory it still holds, so it is stopped where it is. The goal lock keeps a
        # new goal from starting meanwhile (and a goal that started first sends its own trajectory)
        if self._hold_on_return.is_set() and self._busy.acquire(blocking=False):
            self._hold_on_return.clear()
            self.get_logger().warning("the arm driver is back after a silence abort; holding the arm")
            # seen to rest off this callback: the watch needs the states that this callback takes in
            threading.Thread(target=self._hold_returned_arm, daemon=True).start()

    def _hold_returned_arm(self) -> None:
        try:
            self._see_arm_to_rest(self._now(), self._hold_arm())
        finally:
            self._busy.release()

    def on_goal(self, _goal) -> GoalResponse:
        if self._stopping.is_set():
            return GoalResponse.REJECT
        if self._busy.locked():
            self.get_logger().warning("refusing a grasp goal: another one is executing (or the arm is being "
                                      "stopped after a silence abort)")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def on_cancel(self, _goal) -> CancelResponse:
        """Stop the arm at once; the goal's loop then sees it to rest and ends the goal as canceled."""
        self._stop_sent = (self._now(), self._hold_arm())
        return CancelResponse.ACCEPT

    # ---- the goal -----------------------------------------------------------------------------
    def execute(self, handle) -> ExecuteGrasp.Result:
        with self._busy:
            return self._execute(handle)

    def _execute(self, handle) -> ExecuteGrasp.Result:
        self._hold_on_return.clear()  # this goal sends its own trajectory
        goal = handle.request
        feedback = ExecuteGrasp.Feedback(phase="plan", progress=0.0)
        handle.publish_feedback(feedback)
        try:
            motion, object_z0 = self._plan(goal)
        except (PlanError, GraspMessageError, RuntimeError, ValueError) as err:
            self.get_logger().error(f"grasp refused before any motion: {err}")
            handle.abort()
            return ExecuteGrasp.Result(success=False, message=f"planning failed: {err}")
        start_wall = self._now() + self.lead_s
        self._send_arm(motion, self.get_clock().now().nanoseconds * 1e-9 + self.lead_s)
        monitor = ExecutionMonitor(motion, start_wall, self.monitor_config)
        period = 1.0 / self.rate
        last_phase = ""
        last_tick = self._now()
        while True:
            now = self._now()
            if now - last_tick > 5 * period:  # this process was not scheduled for a while: let the states that
                last_tick = now              # queued meanwhile arrive before judging the drivers silent
                time.sleep(2 * period)
                continue
            last_tick = now
            if handle.is_cancel_requested:  # on_cancel has sent the stop already
                self._see_arm_to_rest(*self._stop_sent)
                handle.canceled()
                return ExecuteGrasp.Result(success=False, message=f"canceled in the {last_phase or 'approach'} phase",
                                           max_tracking_error=monitor.max_tracking_error)
            if self._stopping.is_set():  # on_stop_signal has held the arm: send nothing more
                handle.abort()
                return ExecuteGrasp.Result(success=False, message=f"grasp_dispatch was stopped in the "
                                           f"{last_phase or 'approach'} phase; the arm was held where it was",
                                           max_tracking_error=monitor.max_tracking_error)
            arm_msg, arm_rx = self.arm_state.get()
            _, hand_rx = self.hand_state.get()
            arm_q, arm_stamp = self._arm_positions(arm_msg)
            verdict = monitor.check(now, arm_q, None if arm_stamp is None else arm_stamp, arm_rx, hand_rx)
            if verdict.status == "abort":
                self.get_logger().error(f"grasp aborted: {verdict.reason}")
                if "arm driver is silent" in verdict.reason:
                    self._hold_on_return.set()
                else:
                    self._see_arm_to_rest(self._now(), self._hold_arm())
                handle.abort()
                return ExecuteGrasp.Result(success=False, message=verdict.reason,
                                           max_tracking_error=monitor.max_tracking_error)
            _, hand_target = monitor.planned(now - start_wall)
            command = JointState(position=float_list(model_to_driver(hand_target)))
            command.header.stamp = self.get_clock().now().to_msg()
            self.hand_pub.publish(command)
            if verdict.phase != last_phase or int(verdict.progress * 20) != int(feedback.progress * 20):
                for phase in self._phases_between(last_phase, verdict.phase):  # a stalled loop skips none
                    feedback.phase, feedback.progress = phase, verdict.progress
                    handle.publish_feedback(feedback)
                last_phase = verdict.phase
            if verdict.status == "done":
                break
            time.sleep(max(0.0, period - (self._now() - now)))
        lifted, note = self._judge_lift(object_z0)
        handle.publish_feedback(ExecuteGrasp.Feedback(phase="done", progress=1.0))
        handle.succeed()
        return ExecuteGrasp.Result(success=True, message=f"grasp executed; {note}", lifted=lifted,
                                   max_tracking_error=monitor.max_tracking_error)

    @staticmethod
    def _phases_between(last: str, now: str) -> list[str]:
        """The phases after `last` up to `now`, in the motion's order (just `now` when not later)."""
        order = list(PHASES) + ["done"]
        if last not in order or now not in order or order.index(now) <= order.index(last):
            return [now]
        return order[order.index(last) + 1: order.index(now) + 1]

    def _plan(self, goal) -> tuple[GraspMotion, float | None]:
        target = goal_from_msg(goal.grasp, self.world_frame)
        if not (math.isfinite(goal.lift_height) and 0.0 <= goal.lift_height <= MAX_LIFT_M):
            raise GraspMessageError(f"lift_height must be 0 (the default) up to {MAX_LIFT_M} m, got {goal.lift_height}")
        deadline = self._now() + self.state_wait_s  # just after start, discovery may still be under way
        while True:
            arm_msg, arm_rx = self.arm_state.get()
            hand_msg, hand_rx = self.hand_state.get()
            now = self._now()
            fresh = [rx is not None and now - rx <= self.monitor_config.silence_timeout for rx in (arm_rx, hand_rx)]
            if all(fresh) or now > deadline:
                break
            time.sleep(0.02)
        if arm_rx is None or now - arm_rx > self.monitor_config.silence_timeout:
            raise RuntimeError("no recent arm state on the arm state topic")
        if hand_rx is None or now - hand_rx > self.monitor_config.silence_timeout:
            raise RuntimeError("no recent hand state on the hand state topic")
        arm_q, _ = self._arm_positions(arm_msg)
        hand_q = self._hand_positions(hand_msg)
        cloud_msg, _ = self.cloud.get()
        cloud = from_pointcloud2(cloud_msg, ["x", "y", "z"]) if cloud_msg is not None else None
        world = CollisionWorld(self.arm.description, self.table, cloud=cloud)
        lift = goal.lift_height if goal.lift_height > 0 else self.lift_default
        planner = GraspPlanner(self.arm, self.planner.ik, replace(self.planner.options, lift_height=lift))
        motion = planner.plan(target, arm_q, hand_q, world, lift=goal.lift)
        obj_msg, obj_rx = self.object.get()
        z0 = obj_msg.pose.position.z if obj_msg is not None and now - obj_rx < 1.0 else None
        return motion, z0

    def _send_arm(self, motion: GraspMotion, start_stamp: float) -> None:
        times, q, v = motion.samples()
        n = motion.arm_joints
        keep = [0]
        for k in range(1, len(times)):
            if times[k] - times[keep[-1]] >= self.sample_s - 1e-9 or k == len(times) - 1:
                keep.append(k)
        msg = JointTrajectory(joint_names=list(self.arm.arm.names))
        sec = int(start_stamp)
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, int((start_stamp - sec) * 1e9)
        for k in keep[1:]:
            msg.points.append(JointTrajectoryPoint(positions=float_list(q[k, :n]), velocities=float_list(v[k, :n]),
                                                   time_from_start=s_to_duration(float(times[k]))))
        self._publish_arm(msg)

    def _hold_arm(self, stop_s: float = _STOP_S) -> float:
        """Decelerate to rest within `stop_s`: a cubic from the current motion to a point half a stopping
        distance ahead, at zero velocity (no backwards jump to a stale position). Returns `stop_s`."""
        arm_msg, _ = self.arm_state.get()
        q, stamp = self._arm_positions(arm_msg)
        if q is None:
            return stop_s
        try:
            v = named_joint_values(arm_msg, self.arm.arm.names, "velocity")
        except ValueError:
            v = np.zeros_like(q)
        age = max(0.0, self._now() - stamp)
        q_stop = np.clip(q + v * (age + 0.5 * stop_s), self.arm.arm.lower, self.arm.arm.upper)
        msg = JointTrajectory(joint_names=list(self.arm.arm.names))
        msg.header.stamp = self.get_clock().now().to_msg()  # start now (and it tells when the stop was sent)
        msg.points.append(JointTrajectoryPoint(positions=float_list(q_stop), velocities=[0.0] * len(q),
                                               time_from_start=s_to_duration(stop_s)))
        self._publish_arm(msg)
        return stop_s

    def _see_arm_to_rest(self, sent_at: float, stop_s: float) -> bool:
        """Watch the arm's states after a stop was sent; while a fresh state shows it still moving, send a
        longer stop from that state. A stale state or a late delivery can give the first stop a start that
        the controller finds too fast and refuses, and then the arm would go on with the old motion."""
        for attempt in range(_STOP_TRIES):
            deadline = sent_at + stop_s + _STOP_MARGIN_S
            while True:
                msg, received = self.arm_state.get()
                fresh = msg is not None and received is not None and received > sent_at + stop_s
                if fresh and _at_rest(msg):
                    return True
                if self._now() > deadline and fresh:
                    break  # still moving
                if self._now() > deadline + _STOP_MARGIN_S:  # no fresh state at all: the driver is silent
                    self.get_logger().error("no arm state after the stop; cannot tell whether the arm is at rest")
                    return False
                time.sleep(0.005)
            if attempt + 1 < _STOP_TRIES:
                self.get_logger().warning(f"the arm still moves {stop_s:.2f} s after a stop; sending a longer one")
                sent_at, stop_s = self._now(), self._hold_arm(2.0 * stop_s)
        self.get_logger().error("the arm did not come to rest after repeated stops")
        return False

    def _follow_client(self, name: str):
        try:
            from control_msgs.action import FollowJointTrajectory
        except ImportError as err:
            raise ValueError("use_follow_joint_trajectory needs control_msgs (ros-jazzy-control-msgs on a ROS "
                             "workstation); it is not importable here") from err
        self._follow_type = FollowJointTrajectory
        return ThreadSafeActionClient(self, FollowJointTrajectory, name, callback_group=self.group)

    def _publish_arm(self, msg: JointTrajectory) -> None:
        """To the controller's topic, or as a FollowJointTrajectory goal (which preempts the running one)."""
        if self.follow is None:
            self.arm_pub.publish(msg)
            return
        if not self.follow.wait_for_server(timeout_sec=1.0):
            self.get_logger().error("FollowJointTrajectory server not available; motion not sent")
            return
        self.follow.send_goal_async(self._follow_type.Goal(trajectory=msg))

    def _arm_positions(self, msg) -> tuple[np.ndarray | None, float | None]:
        if msg is None:
            return None, None
        try:
            q = named_joint_values(msg, self.arm.arm.names)
        except ValueError:
            return None, None
        # the state's stamp on the dispatcher's monotonic clock: ROS time now minus its age
        age = self.get_clock().now().nanoseconds * 1e-9 - time_to_s(msg.header.stamp)
        return q, self._now() - max(0.0, age)

    def _hand_positions(self, msg) -> np.ndarray:
        try:
            return named_joint_values(msg, self.arm.hand.names)
        except ValueError as err:
            raise RuntimeError(f"hand state lacks the LEAP joints ({err})") from err

    def _judge_lift(self, z0: float | None) -> tuple[bool, str]:
        if z0 is None:
            return False, "no object pose, so the lift was not measured"
        time.sleep(_LIFT_SETTLE_S)
        msg, _ = self.object.get()
        rise = msg.pose.position.z - z0
        return rise >= 0.03, f"object rose {100 * rise:.1f} cm"


def main(args: list[str] | None = None) -> int:
    return run_node(GraspDispatch, args, threads=4)
