"""The demo: mock Gen3 + LEAP drivers through the launcher, one arm trajectory
and one hand pose, then the final joint states and the tracking error.

Later stages (perception, planning, dispatch) extend this same command.
"""

from __future__ import annotations

import os
import threading
import time
from dataclasses import dataclass, field

import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rich.console import Console
from rich.table import Table
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from afforddex_core.control.trajectory import JointTrajectory as CoreTrajectory
from afforddex_core.control.trajectory import TrajectoryPoint, plan_trajectory
from afforddex_core.launch import Launcher, load_launch_file
from afforddex_core.resources import share_path
from afforddex_core.robots.gen3 import GEN3_6DOF
from afforddex_core.robots.leap_hand import LEAP_HAND, model_to_driver
from afforddex_msgs.msg import TrajectoryControllerStatus
from afforddex_ros.conversions import s_to_duration, time_to_s
from afforddex_ros.params import float_list
from afforddex_ros.ros_env import isolated_ros_env
from afforddex_ros.stop_signals import (
    Stopped,
    ignore_stop_signals,
    rclpy_init_without_signals,
    signals_raise_stopped,
)

ARM_OFFSET = np.array([0.30, -0.20, 0.25, 0.40, -0.30, 0.50])  # rad, added to the start pose
HAND_GRASP = np.array([0.0, 1.0, 0.8, 0.6, 0.0, 1.0, 0.8, 0.6, 0.0, 1.0, 0.8, 0.6, 1.2, 0.6, 0.4, 0.4])  # model rad
TOLERANCE = 1e-3


@dataclass
class _Recorder:
    arm: list[tuple[float, np.ndarray]] = field(default_factory=list)
    hand: list[tuple[float, np.ndarray]] = field(default_factory=list)
    status: list[TrajectoryControllerStatus] = field(default_factory=list)
    lock: threading.Lock = field(default_factory=threading.Lock)


class DemoClient(Node):
    def __init__(self) -> None:
        super().__init__("afforddex_demo")
        self.rec = _Recorder()
        status_qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                                durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.create_subscription(JointState, "/joint_states", self._on_arm, 50)
        self.create_subscription(JointState, "/leap_hand/joint_states", self._on_hand, 50)
        self.create_subscription(TrajectoryControllerStatus, "/joint_trajectory_controller/status",
                                 self._on_status, status_qos)
        self.arm_pub = self.create_publisher(JointTrajectory, "/joint_trajectory_controller/joint_trajectory", 10)
        self.hand_pub = self.create_publisher(JointState, "/cmd_leap", 10)

    def _on_arm(self, msg: JointState) -> None:
        order = [list(msg.name).index(n) for n in GEN3_6DOF.names]
        with self.rec.lock:
            self.rec.arm.append((time_to_s(msg.header.stamp), np.asarray(msg.position)[order]))

    def _on_hand(self, msg: JointState) -> None:
        with self.rec.lock:
            self.rec.hand.append((time_to_s(msg.header.stamp), np.asarray(msg.position)))

    def _on_status(self, msg: TrajectoryControllerStatus) -> None:
        with self.rec.lock:
            self.rec.status.append(msg)

    def now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9


def _wait(pred, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not pred():
        if time.monotonic() > deadline:
            raise TimeoutError(f"timed out after {timeout:.0f} s waiting for {what}")
        time.sleep(0.02)


def _drive(client: DemoClient, console: Console, timeout: float) -> bool:
    rec = client.rec
    _wait(lambda: rec.arm and rec.hand, timeout, "/joint_states and /leap_hand/joint_states")
    _wait(lambda: client.arm_pub.get_subscription_count() and client.hand_pub.get_subscription_count(),
          timeout, "the drivers' command subscriptions")
    q_start = rec.arm[-1][1]
    target = GEN3_6DOF.clamp(q_start + ARM_OFFSET)
    points = [TrajectoryPoint(time=float(k), positions=list(q_start + (target - q_start) * k / 3)) for k in (1, 2, 3)]
    plan = plan_trajectory(CoreTrajectory(GEN3_6DOF.names, points), GEN3_6DOF, q_start)
    start = client.now_s() + 0.3
    msg = JointTrajectory()
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(start), int((start % 1) * 1e9)
    msg.joint_names = list(GEN3_6DOF.names)
    for p in points:
        msg.points.append(JointTrajectoryPoint(positions=float_list(p.positions), time_from_start=s_to_duration(p.time)))
    client.arm_pub.publish(msg)
    client.hand_pub.publish(JointState(position=float_list(model_to_driver(HAND_GRASP))))
    console.print(f"sent a 3-point arm trajectory ({plan.duration:.1f} s) and a LEAP grasp pose on /cmd_leap")
    _wait(lambda: any(s.state == TrajectoryControllerStatus.DONE for s in rec.status), timeout + plan.duration,
          "the arm controller to report DONE")
    time.sleep(0.5)  # ten hand time constants at the default 0.05 s
    with rec.lock:
        arm, hand = list(rec.arm), list(rec.hand)
    during = [(t, q) for t, q in arm if start <= t <= start + plan.duration]
    tracking = max(float(np.max(np.abs(q - plan.sample(t - start)[0]))) for t, q in during)
    reached = next((t for t, q in arm if t >= start and np.max(np.abs(q - target)) < TOLERANCE), float("nan"))
    arm_final, hand_final = arm[-1][1], hand[-1][1]
    table = Table(title="final joint states")
    for col in ("joint", "target (rad)", "final (rad)", "error (rad)"):
        table.add_column(col, justify="right")
    for name, tq, fq in zip(GEN3_6DOF.names + LEAP_HAND.names, np.r_[target, HAND_GRASP], np.r_[arm_final, hand_final], strict=False):
        table.add_row(name, f"{tq:+.4f}", f"{fq:+.4f}", f"{abs(fq - tq):.2e}")
    console.print(table)
    arm_err = float(np.max(np.abs(arm_final - target)))
    hand_err = float(np.max(np.abs(hand_final - HAND_GRASP)))
    console.print(f"arm: final error {arm_err:.2e} rad, max tracking error during motion {tracking:.2e} rad "
                  f"over {len(during)} states, final point reached {reached - start - plan.duration:+.3f} s "
                  f"after its time_from_start")
    console.print(f"hand: final error {hand_err:.2e} rad")
    ok = arm_err < TOLERANCE and hand_err < TOLERANCE and tracking < 10 * TOLERANCE
    console.print("[bold green]demo passed[/]" if ok else "[bold red]demo failed[/]")
    return ok


def run_demo(timeout: float = 30.0, isolate: bool = True) -> int:
    console = Console()
    env = isolated_ros_env() if isolate else dict(os.environ)
    os.environ.update(env)
    launch = Launcher(load_launch_file(share_path("launch/mock_hardware.yaml")), env=env)
    console.print(f"[bold]AffordDex demo[/]: mock Gen3 + LEAP drivers (ROS_DOMAIN_ID={env.get('ROS_DOMAIN_ID', '0')})")
    launch.start()
    rclpy_init_without_signals()
    client = DemoClient()
    executor = SingleThreadedExecutor()
    executor.add_node(client)
    spin = threading.Thread(target=executor.spin, daemon=True)
    spin.start()
    stopped: Stopped | None = None
    with signals_raise_stopped():  # Ctrl-C or SIGTERM: the drivers are stopped all the same
        try:
            ok = _drive(client, console, timeout)
        except TimeoutError as exc:
            console.print(f"[bold red]demo failed[/]: {exc}")
            ok = False
        except Stopped as exc:
            console.print(f"[bold red]demo {exc}[/]")
            stopped, ok = exc, False
        finally:
            ignore_stop_signals()  # the drivers' stop must finish (bounded by the launcher's grace)
            executor.shutdown()
            spin.join(timeout=5.0)
            client.destroy_node()
            rclpy.try_shutdown()
            code = launch.stop()
    if code not in (0, None):
        console.print(f"[red]launcher ended with status {code}: {launch.reason}[/]")
    if stopped is not None:
        return stopped.exit_code
    return 0 if ok and code in (0, None) else 1
