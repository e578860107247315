"""The end-to-end demo (`afforddex demo`): recorded wrist frames -> scene cloud -> PlanGrasp -> ExecuteGrasp
on the MuJoCo twin -> was the mug lifted?

The suite of launch/demo.yaml runs through the launcher, each node its own process, on an isolated ROS domain.
This client node then: starts a capture on cloud_fusion, replays the demo bag into it (the cloud_replay node,
its own process), finishes the capture, calls PlanGrasp with the command, and executes the ranked grasps in
order with ExecuteGrasp until one lifts the object (a grasp the arm cannot reach is refused by the dispatcher
before any motion, and the next one is taken; at most `attempts` grasps are executed). After a grasp that moved
but did not lift, the twin is set again (sim_world's reset: the arm home, the hand open, the mug where the bag
saw it), as a person would put a knocked mug back before the next try. It records the run's
topics to an MCAP bag, draws the affordance and the chosen grasp, prints the Instruction, the per-stage
timings, the grasps' scores and the outcome, and exits 0 only if the object was lifted.
"""

from __future__ import annotations

import json
import os
import shutil
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rich.console import Console
from rich.table import Table
from sensor_msgs.msg import PointCloud2
from std_srvs.srv import Trigger

from afforddex_core.hand.config import load_hand_config
from afforddex_core.hand.model import HandModel
from afforddex_core.launch import Launcher, load_launch_file
from afforddex_core.launch.description import LaunchDescription, NodeSpec
from afforddex_core.perception.bags import Topics, read_messages
from afforddex_core.perception.demo_bag import make_demo_bag
from afforddex_core.perception.ros_formats import pose_to_matrix
from afforddex_core.render.plan_png import plan_png
from afforddex_core.resources import share_path
from afforddex_core.viewer.plan_file import plan_from_hands, save_plan
from afforddex_msgs.action import ExecuteGrasp
from afforddex_msgs.srv import PlanGrasp
from afforddex_ros.action_client import ThreadSafeActionClient
from afforddex_ros.demo_config import DemoConfig
from afforddex_ros.planner_msgs import affordance_from_cloud
from afforddex_ros.recorder import TopicRecorder
from afforddex_ros.ros_env import isolated_ros_env
from afforddex_ros.service_call import call_with_resend
from afforddex_ros.stop_signals import (
    Stopped,
    ignore_stop_signals,
    rclpy_init_without_signals,
    signals_raise_stopped,
)

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
REPLAYED = [Topics.depth, Topics.info, Topics.pose]  # the twin publishes the arm's own /joint_states
RECORDED = [*REPLAYED, "/afforddex/scene_cloud", "/afforddex/affordance", "/afforddex/grasp_markers",
            "/afforddex/instruction", "/afforddex/object_pose", "/joint_states", "/leap_hand/joint_states",
            "/joint_trajectory_controller/joint_trajectory", "/joint_trajectory_controller/status", "/cmd_leap"]


@dataclass
class Attempt:
    rank: int
    score: float
    executed: bool
    lifted: bool
    message: str
    twin_reset: bool = False  # the twin was set again after it (the mug back where it stood)


@dataclass
class DemoReport:
    out: Path
    instruction: dict = field(default_factory=dict)
    stages: dict[str, float] = field(default_factory=dict)  # the planner's per-stage seconds
    steps: dict[str, float] = field(default_factory=dict)  # the demo's own steps, wall seconds
    attempts: list[Attempt] = field(default_factory=list)
    lifted: bool = False
    error: str = ""


class StepFailed(RuntimeError):
    pass


class DemoClient(Node):
    def __init__(self) -> None:
        super().__init__("afforddex_grasp_demo")
        self.cloud: PointCloud2 | None = None
        self.object_pose: PoseStamped | None = None
        self.create_subscription(PointCloud2, "/afforddex/scene_cloud", self._on_cloud, LATCHED)
        self.create_subscription(PoseStamped, "/afforddex/object_pose", self._on_object, 10)
        self.fusion_received: dict[str, int] = {}  # cloud_fusion's received counts, from /diagnostics
        self.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, 10)
        self.start_capture = self.create_client(Trigger, "/cloud_fusion/start_capture")
        self.finish_capture = self.create_client(Trigger, "/cloud_fusion/finish_capture")
        self.plan = self.create_client(PlanGrasp, "/afforddex/plan_grasp")
        self.reset_twin = self.create_client(Trigger, "/sim_world/reset")
        self.execute = ThreadSafeActionClient(self, ExecuteGrasp, "/afforddex/execute_grasp")

    def _on_cloud(self, msg: PointCloud2) -> None:
        self.cloud = msg

    def _on_object(self, msg: PoseStamped) -> None:
        self.object_pose = msg

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.name == "afforddex/cloud_fusion":
                self.fusion_received = {kv.key[len("received_"):]: int(kv.value) for kv in status.values
                                        if kv.key.startswith("received_")}

    def call(self, client, request, timeout: float, attempts: int = 1):
        """The reply within `timeout`; a request safe to repeat is sent up to `attempts` times (service_call)."""
        if not client.wait_for_service(timeout_sec=timeout):
            raise StepFailed(f"{client.srv_name} is not up")
        reply = call_with_resend(client, request, timeout, attempts)
        if reply is not None:
            return reply
        raise StepFailed(f"{client.srv_name} gave no reply within {timeout:.0f} s")

    def execute_grasp(self, grasp, timeout: float, on_feedback: Callable[[str, float], None]):
        done = threading.Event()
        goal = self.execute.send_goal_async(ExecuteGrasp.Goal(grasp=grasp, lift=True),
                                            feedback_callback=lambda m: on_feedback(m.feedback.phase,
                                                                                    m.feedback.progress))
        goal.add_done_callback(lambda _: done.set())
        if not done.wait(30.0) or not goal.result().accepted:
            raise StepFailed("grasp_dispatch did not accept the ExecuteGrasp goal")
        wrapped = self.execute.result(goal.result(), timeout)  # asked again should its reply go missing
        if wrapped is None:
            goal.result().cancel_goal_async()
            raise StepFailed(f"ExecuteGrasp gave no result within {timeout:.0f} s")
        return wrapped.result


def _wait(pred: Callable[[], object], timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not pred():
        if time.monotonic() > deadline:
            raise StepFailed(f"timed out after {timeout:.0f} s waiting for {what}")
        time.sleep(0.05)


class _PhaseLog(list):
    """The phases an ExecuteGrasp goal reported, each once, in order."""

    def note(self, phase: str, _progress: float) -> None:
        if not self or self[-1] != phase:
            self.append(phase)


def _grasp_arrays(msg, hand: HandModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    p, q = msg.wrist_pose.position, msg.wrist_pose.orientation
    pose = pose_to_matrix((p.x, p.y, p.z), (q.x, q.y, q.z, q.w))
    names = list(msg.joint_names)
    joints = np.asarray(msg.joint_positions)[[names.index(n) for n in hand.joint_names]]
    return pose[:3, :3], pose[:3, 3], joints


def _set_twin_again(client: DemoClient, cfg: DemoConfig, p0: np.ndarray, say) -> None:
    """sim_world's reset, then wait until the twin reports the mug back where it stood (`p0`, m)."""
    reply = client.call(client.reset_twin, Trigger.Request(), cfg.step_s)
    if not reply.success:
        raise StepFailed(f"sim_world reset: {reply.message}")
    client.object_pose = None

    def back() -> bool:
        pose = client.object_pose
        p = None if pose is None else pose.pose.position
        return p is not None and float(np.max(np.abs(np.array([p.x, p.y, p.z]) - p0))) < 0.002

    _wait(back, cfg.step_s, "the twin's mug back at its start")
    say(f"twin set again for the next grasp ({reply.message})")


def _replay(bag: Path, env: dict[str, str], log) -> Launcher:
    spec = NodeSpec(name="cloud_replay", executable="cloud_replay", exit_ends_launch=True,
                    inline_parameters={"bag": str(bag), "topics": REPLAYED, "exit_when_done": True,
                                       "wait_for_subscribers": REPLAYED, "start_delay_s": 1.0,
                                       "min_subscribers": 2,  # cloud_fusion and this node's recorder
                                       "rate": 2.0})  # fusion pairs frames and poses by stamp: any speed fuses alike
    return Launcher(LaunchDescription(nodes=(spec,)), output=log, env=env).start()


def _drive(client: DemoClient, cfg: DemoConfig, report: DemoReport, env: dict[str, str], log, say) -> None:
    watch = time.perf_counter()

    def lap(step: str) -> None:
        nonlocal watch
        now = time.perf_counter()
        report.steps[step] = now - watch
        watch = now

    for c in (client.start_capture, client.finish_capture, client.plan, client.reset_twin):
        if not c.wait_for_service(timeout_sec=cfg.startup_s):
            raise StepFailed(f"{c.srv_name} did not come up within {cfg.startup_s:.0f} s (see nodes.log)")
    if not client.execute.wait_until_answered(timeout_sec=cfg.startup_s):
        raise StepFailed("the ExecuteGrasp action server did not come up (or did not answer)")
    _wait(lambda: client.object_pose is not None, cfg.startup_s, "the twin's object pose")
    start = client.object_pose.pose.position
    p0 = np.array([start.x, start.y, start.z])
    lap("startup")
    say(f"suite up in {report.steps['startup']:.1f} s; replaying the demo bag into cloud_fusion")

    frames = sum(1 for topic, *_ in read_messages(cfg.out / "demo_bag", [Topics.depth]))
    for take in (1, 2):  # a capture that lost frames (a slow machine's late discovery) is taken once more
        before = dict(client.fusion_received)
        reply = client.call(client.start_capture, Trigger.Request(), cfg.step_s, attempts=3)  # restarts it
        if not reply.success:
            raise StepFailed(f"start_capture: {reply.message}")
        replay = _replay(cfg.out / "demo_bag", env, log)
        code = replay.wait(cfg.step_s)
        if code is None:
            replay.stop()
            raise StepFailed(f"the replay did not end within {cfg.step_s:.0f} s")
        if code != 0:
            raise StepFailed(f"the replay ended with status {code}: {replay.reason}")

        def got(before: dict[str, int] = before) -> dict[str, int]:
            return {k: v - before.get(k, 0) for k, v in client.fusion_received.items()}

        try:  # every frame and CameraInfo delivered before the capture ends (cloud_fusion reports about 1 Hz)
            _wait(lambda: got().get("depth", 0) >= frames and got().get("camera_info", 0) >= frames, 10.0,
                  "cloud_fusion to receive every frame")
            break
        except StepFailed:
            say(f"cloud_fusion received {got()} of {frames} frames; "
                + ("replaying the bag again" if take == 1 else "fusing what arrived"))
    client.cloud = None
    reply = client.call(client.finish_capture, Trigger.Request(), cfg.step_s, attempts=3)  # repeats its answer
    if not reply.success:
        raise StepFailed(f"finish_capture: {reply.message}")
    _wait(lambda: client.cloud is not None, cfg.step_s, "the fused scene cloud")
    lap("capture")
    say(f"scene cloud: {reply.message}")

    plan = client.call(client.plan, PlanGrasp.Request(command=cfg.command, num_grasps=cfg.grasps), cfg.step_s)
    lap("plan")
    if not plan.success:
        raise StepFailed(f"PlanGrasp: {plan.message}")
    ins = plan.instruction
    report.instruction = {"sentence": ins.sentence, "category": ins.category, "part": ins.part,
                          "direction": ins.direction, "intention": ins.intention}
    report.stages = dict(zip(plan.stage_names, plan.stage_seconds, strict=True))
    say(f"instruction: {ins.sentence!r} (category {ins.category}, part {ins.part}, direction "
        f"{ins.direction or '-'}, intention {ins.intention or '-'})")
    say(f"PlanGrasp: {plan.message}")
    say("planner stages: " + ", ".join(f"{k} {v:.3f} s" for k, v in report.stages.items())
        + f"; PlanGrasp call {report.steps['plan']:.2f} s")
    table = Table(title=f"{len(plan.grasps)} ranked grasps")
    for col in ("rank", "score", "max pen (mm)", "affordance contact", "palm (m)"):
        table.add_column(col, justify="right")
    for i, g in enumerate(plan.grasps):
        p = g.wrist_pose.position
        table.add_row(str(i + 1), f"{g.score:.3f}", f"{g.max_penetration * 1e3:.2f}", f"{g.affordance_contact:.2f}",
                      f"({p.x:.3f}, {p.y:.3f}, {p.z:.3f})")
    Console().print(table)
    hand = HandModel(load_hand_config("leap_right"))
    points, affordance = affordance_from_cloud(plan.affordance)
    plan_png(cfg.out / "affordance.png", points, affordance, [], hand, f"affordance: {ins.sentence}")
    hands = [_grasp_arrays(g, hand) for g in plan.grasps]
    save_plan(cfg.out / "plan.npz", plan_from_hands(points, affordance, hands, [g.score for g in plan.grasps],
                                                    ins.sentence))

    executed = 0
    for i, g in enumerate(plan.grasps):
        if executed >= cfg.attempts:
            break
        phases = _PhaseLog()
        result = client.execute_grasp(g, cfg.step_s, phases.note)
        moved = any(p in ("approach", "grasp") for p in phases)
        executed += moved
        report.attempts.append(Attempt(i + 1, float(g.score), moved, bool(result.lifted), result.message))
        say(f"grasp {i + 1}: " + (f"executed ({' -> '.join(phases)}); " if moved else "not executed: ")
            + f"{result.message}" + ("; LIFTED" if result.lifted else ""))
        if result.lifted:
            report.lifted = True
            plan_png(cfg.out / "chosen_grasp.png", points, affordance, [hands[i]], hand,
                     f"grasp {i + 1} of {len(plan.grasps)} (score {g.score:.3f}): lifted")
            break
        if moved and executed < cfg.attempts:
            _set_twin_again(client, cfg, p0, say)
            report.attempts[-1].twin_reset = True
    lap("execute")


def run_grasp_demo(cfg: DemoConfig = DemoConfig()) -> int:
    console = Console()
    say = console.print
    run_dir = cfg.out / datetime.now().strftime("run_%Y%m%d_%H%M%S")
    while run_dir.exists():  # never write over an earlier run
        run_dir = run_dir.with_name(run_dir.name + "_")
    run_dir.mkdir(parents=True)
    cfg = DemoConfig(**{**cfg.__dict__, "out": run_dir})
    report = DemoReport(run_dir)
    env = isolated_ros_env() if cfg.isolate else dict(os.environ)
    os.environ.update(env)
    start = time.perf_counter()
    say(f"[bold]AffordDex end-to-end demo[/]: {cfg.command!r} on the MuJoCo twin "
        f"(ROS_DOMAIN_ID={env.get('ROS_DOMAIN_ID', '0')}); output in {run_dir}")
    make_demo_bag(run_dir / "demo_bag")
    log = (run_dir / "nodes.log").open("w")
    launch = Launcher(load_launch_file(share_path("launch/demo.yaml")), output=log, env=env).start()
    rclpy_init_without_signals()
    client = DemoClient()
    recorder = TopicRecorder(client, run_dir / "run_mcap", RECORDED)
    executor = MultiThreadedExecutor(num_threads=4)
    executor.add_node(client)
    spin = threading.Thread(target=executor.spin, daemon=True)
    spin.start()
    stop_discovery = threading.Event()

    def discover() -> None:
        while not stop_discovery.is_set() and recorder.discover():
            time.sleep(0.2)

    threading.Thread(target=discover, daemon=True).start()
    stopped: Stopped | None = None
    with signals_raise_stopped():  # Ctrl-C or SIGTERM: the nodes are stopped and the report written all the same
        try:
            _drive(client, cfg, report, env, log, say)
        except StepFailed as exc:
            report.error = str(exc)
        except Stopped as exc:
            stopped, report.error = exc, str(exc)
        finally:
            ignore_stop_signals()  # the nodes' stop, the bag and the report must finish (each bounded)
            stop_discovery.set()
            recorder.close()
            executor.shutdown()
            spin.join(timeout=5.0)
            client.destroy_node()
            rclpy.try_shutdown()
            code = launch.stop()
            log.close()
        report.steps["total"] = time.perf_counter() - start
        (run_dir / "report.json").write_text(json.dumps({
            "command": cfg.command, "instruction": report.instruction, "planner_stages_s": report.stages,
            "steps_s": report.steps, "attempts": [a.__dict__ for a in report.attempts], "lifted": report.lifted,
            "error": report.error, "recorded": recorder.counts}, indent=1))
    shutil.rmtree(run_dir / "demo_bag", ignore_errors=True)  # made again by every run; the MCAP keeps what was sent
    if report.error:
        say(f"[bold red]demo failed[/]: {report.error}")
        say(f"node output: {run_dir / 'nodes.log'}")
    say("steps: " + ", ".join(f"{k} {v:.1f} s" for k, v in report.steps.items()))
    written = [run_dir / n for n in ("affordance.png", "chosen_grasp.png", "report.json") if (run_dir / n).exists()]
    plan = run_dir / "plan.npz"
    say(f"recorded {sum(recorder.counts.values())} messages on {sum(1 for v in recorder.counts.values() if v)} "
        f"topics to {run_dir / 'run_mcap'}; wrote " + ", ".join(str(p) for p in written)
        + (f", {plan} (afforddex view {plan})" if plan.exists() else ""))
    if code not in (0, None):
        say(f"[red]launcher ended with status {code}: {launch.reason}[/]")
    say("[bold green]object lifted: demo passed[/]" if report.lifted else "[bold red]object not lifted: demo failed[/]")
    if stopped is not None:
        return stopped.exit_code
    return 0 if report.lifted and not report.error else 1
