"""Node `grasp_generation`: the PlanGrasp service (intention -> affordance -> GFM -> optimisation -> ranking).

Service    /afforddex/plan_grasp (afforddex_msgs/srv/PlanGrasp): a command and/or an Instruction, a cloud
           (empty: the latest /afforddex/scene_cloud, waited for up to cloud_wait_s if none has come yet), an
           optional image, how many grasps -> ranked DexGrasps, the affordance cloud, the Instruction,
           per-stage timings, success and message.
Calls      /afforddex/parse_intention and /afforddex/generate_affordance when they are up (a command is
           parsed there, the map predicted there); when one is not, the same stage runs in this process
           and the message says so.
Publishes  /afforddex/grasp_markers (MarkerArray: the ranked hands), /afforddex/affordance.
Subscribes /afforddex/scene_cloud, and /joint_states (the Gen3's) for the execution check: each grasp's motion is
           planned from the arm's latest joints when they are fresh, else from its home pose (the message says so).
A PlanGrasp callback waits for the replies of the services it calls. Those replies arrive on a helper node
with an executor thread of its own: were they delivered by the service's executor, enough concurrent
PlanGrasp requests would hold all of its threads waiting, and no thread would be left to deliver a reply.
"""

from __future__ import annotations

import dataclasses
import threading
import time

import numpy as np
import rclpy
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState, PointCloud2
from visualization_msgs.msg import MarkerArray

from afforddex_core.arm.arm_model import DEFAULT_BASE_XYZ_RPY, ArmModel
from afforddex_core.arm.collision import Table
from afforddex_core.arm.reachability import ArmReachability
from afforddex_core.planner import GraspPlanner, PlannerConfig, PlanningError, PlanResult, Stopwatch
from afforddex_msgs.srv import GenerateAffordance, ParseIntention, PlanGrasp
from afforddex_ros.conversions import named_joint_values
from afforddex_ros.instruction_conversions import instruction_from_msg, instruction_to_msg, optional_image
from afforddex_ros.latest_cloud import LatestCloud, declare_cloud_wait
from afforddex_ros.node_main import run_node
from afforddex_ros.params import declare, declare_pose
from afforddex_ros.planner_msgs import (
    affordance_cloud,
    affordance_from_cloud,
    cloud_points,
    grasp_markers,
    grasp_to_msg,
)
from afforddex_ros.service_call import call_with_resend

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


class ServiceFailed(RuntimeError):
    pass


class GraspGenerationNode(Node):
    def __init__(self) -> None:
        super().__init__("grasp_generation")
        afm = declare(self, "afm_checkpoint", "", "AFM checkpoint (empty: the shipped LEAP / Open Set A model)")
        gfm = declare(self, "gfm_checkpoint", "", "GFM checkpoint (empty: the shipped model)")
        cfg = PlannerConfig(
            afm_steps=declare(self, "afm_steps", 10, "Euler steps of the affordance flow", low=1, high=1000),
            gfm_steps=declare(self, "gfm_steps", 20, "Euler steps of the grasp flow", low=1, high=1000),
            num_grasps=declare(self, "num_grasps", 8, "Grasps when a request asks for 0", low=1, high=256))
        temperature = declare(self, "gfm_temperature", -1.0, "Starting-noise scale of the grasp flow (below 1: "
                              "fewer, surer grasps; negative: the checkpoint's)", low=-1.0, high=10.0)
        cfg = dataclasses.replace(cfg, gfm_temperature=temperature if temperature >= 0.0 else None)
        iterations = declare(self, "optimize_iterations", 200, "Affordance-guided optimisation steps", low=0,
                             high=10000)
        self.timeout = declare(self, "service_timeout_s", 30.0, "Wait for intention/affordance replies (s)",
                               low=0.1, high=600.0)
        self.frame = declare(self, "world_frame", "world", "Frame of clouds without a frame_id and of the grasps")
        service = declare(self, "service_name", "/afforddex/plan_grasp", "PlanGrasp service name")
        cloud_topic = declare(self, "scene_cloud_topic", "/afforddex/scene_cloud", "Latest fused scene cloud")
        intention = declare(self, "intention_service", "/afforddex/parse_intention", "ParseIntention service")
        affordance = declare(self, "affordance_service", "/afforddex/generate_affordance",
                             "GenerateAffordance service")
        use_table = declare(self, "use_table", True,
                            "Keep the hand above the table top in the optimisation (false: no table term)")
        table_z = declare(self, "table_top_z", 0.0, "z of the table top in world_frame (m)", low=-10.0, high=10.0)
        clearance = declare(self, "table_clearance", cfg.optimize.table_margin,
                            "How far above the table top the hand's collision spheres stay (m)", low=0.0, high=0.1)
        compiled = declare(self, "compile", False,
                           "torch.compile the GFM's network and the optimisation's steps: about 1 s less per "
                           "request on 2 CPU cores; the node compiles for num_grasps at start (about a minute); "
                           "a request for another grasp count runs in batches of num_grasps, without compiling")
        fixtures = declare(self, "fixtures", "", "Known fixtures whose points get no affordance when the AFM runs "
                           "here: all, none or some of base,holder,stand (empty: the AFM file's)")
        cfg = dataclasses.replace(cfg, compiled=compiled, fixtures=fixtures or None, table_top_z=table_z,
                                  optimize=dataclasses.replace(
            cfg.optimize, iterations=iterations, table_z=table_z if use_table else None, table_margin=clearance))
        reach = None
        self.arm_state: tuple[JointState, float] | None = None  # the latest arm state and when it arrived
        arm_state_topic = declare(self, "arm_state_topic", "/joint_states",
                                  "Gen3 JointState: the execution check plans each motion from the latest")
        self.arm_state_age = declare(self, "arm_state_max_age_s", 1.0, "An older arm state is not used: the check "
                                     "plans from the home pose", low=0.01, high=3600.0)
        if declare(self, "check_reachability", True,
                   "Rank grasps the arm cannot execute last (with check_motion: as grasp_dispatch would plan them "
                   "from the arm's latest state, else home; without: IK of the grasp and pre-grasp poses)"):
            base = declare_pose(self, "base_pose", DEFAULT_BASE_XYZ_RPY,
                                "Arm base in world_frame: x y z roll pitch yaw (as grasp_dispatch's)")
            reach = ArmReachability(
                ArmModel(base=base),
                declare(self, "approach_distance", 0.10,
                        "Pre-grasp back-off checked for reachability (m, as grasp_dispatch's)", low=0.0, high=0.5),
                motion=declare(self, "check_motion", True,
                               "Plan each grasp's whole motion (approach from home, closing, squeeze, lift) against "
                               "the table and the cloud, as grasp_dispatch does: about 0.1 s a grasp"),
                table=Table(top_z=table_z))
        self.planner = GraspPlanner(afm or None, gfm or None, cfg, reachability=reach)
        self.lock = threading.Lock()
        self.latest = LatestCloud(declare_cloud_wait(self))
        group = ReentrantCallbackGroup()
        self.create_subscription(PointCloud2, cloud_topic, self._on_cloud, LATCHED, callback_group=group)
        self.arm_topic = arm_state_topic
        if reach is not None:
            self.arm_names = reach.arm.arm.names
            self.create_subscription(JointState, arm_state_topic, self._on_arm_state, 10, callback_group=group)
        # the clients live on a helper node spun by its own thread (see the module docstring)
        self.client_node = rclpy.create_node(f"{self.get_name()}_clients", namespace=self.get_namespace(),
                                             context=self.context)
        self.client_executor = SingleThreadedExecutor(context=self.context)
        self.client_executor.add_node(self.client_node)
        self.client_thread = threading.Thread(target=self._spin_clients, daemon=True)
        self.client_thread.start()
        self.intention = self.client_node.create_client(ParseIntention, intention)
        self.affordance = self.client_node.create_client(GenerateAffordance, affordance)
        self.markers = self.create_publisher(MarkerArray, "/afforddex/grasp_markers", LATCHED)
        self.affordance_pub = self.create_publisher(PointCloud2, "/afforddex/affordance", LATCHED)
        if compiled:  # before the service is up: its first request would otherwise wait for the compiler
            self.get_logger().info(f"compiling the planner for {cfg.num_grasps} grasps (about a minute at first; "
                                   "torch's compile cache makes a restart faster)")
            self.get_logger().info(f"compiled in {self.planner.warm_up(cfg.num_grasps):.0f} s")
        self.create_service(PlanGrasp, service, self.on_plan, callback_group=group)
        self.get_logger().info(f"grasp_generation ready: service {service} (GFM {cfg.gfm_steps} steps, "
                               f"{iterations} optimisation iterations)")

    def _spin_clients(self) -> None:
        try:
            self.client_executor.spin()
        except Exception:
            if self.context.ok():
                raise
            # SIGTERM shut the context down under the wait (rclpy's signal handler): the node is going anyway

    def destroy_node(self) -> None:
        self.client_executor.shutdown(timeout_sec=2.0)
        self.client_thread.join(timeout=2.0)
        self.client_node.destroy_node()
        super().destroy_node()

    def _on_cloud(self, msg: PointCloud2) -> None:
        self.latest.put(msg)

    def _on_arm_state(self, msg: JointState) -> None:
        self.arm_state = (msg, time.monotonic())

    def _arm_start(self, notes: list[str]) -> np.ndarray | None:
        """The arm's latest joints for the execution check, or None (home) with a note saying why."""
        if self.planner.reachability is None:
            return None
        state = self.arm_state
        if state is None or time.monotonic() - state[1] > self.arm_state_age:
            notes.append(f"no arm state within {self.arm_state_age:g} s on {self.arm_topic}: the execution check "
                         "planned from the home pose")
            return None
        try:
            q = named_joint_values(state[0], self.arm_names)
        except ValueError:
            notes.append(f"the arm state on {self.arm_topic} lacks the Gen3 joints: the execution check planned "
                         "from the home pose")
            return None
        if not np.all(np.isfinite(q)):
            notes.append(f"the arm state on {self.arm_topic} is not finite: the execution check planned from the "
                         "home pose")
            return None
        return q

    def _call(self, client, request, attempts: int = 3):
        """The reply, or None when the service is not up. A request sent just as a server appears can go
        unanswered (its reply reader not yet matched), so an unanswered request is sent again."""
        if not client.service_is_ready():
            return None
        reply = call_with_resend(client, request, self.timeout, attempts)
        if reply is not None:
            return reply
        raise ServiceFailed(f"{client.srv_name} gave no reply within {self.timeout:.0f} s")

    def on_plan(self, request, response):
        start = time.perf_counter()
        try:
            result, notes = self._plan(request)
        except (PlanningError, ServiceFailed, ValueError) as err:
            response.success, response.message = False, str(err)
            self.get_logger().warning(f"PlanGrasp refused: {err}")
            return response
        except Exception as err:  # never let one request take the node down
            response.success, response.message = False, f"internal error: {type(err).__name__}: {err}"
            self.get_logger().error(response.message)
            return response
        stamp = self.get_clock().now().to_msg()
        response.instruction = instruction_to_msg(result.instruction)
        response.affordance = affordance_cloud(result.points, result.affordance, self.frame, stamp)
        response.grasps = [grasp_to_msg(g, self.frame) for g in result.grasps]
        response.stage_names = list(result.timings)
        response.stage_seconds = [float(v) for v in result.timings.values()]
        response.success = result.success
        notes = notes + result.limitations
        response.message = result.message + (f" ({time.perf_counter() - start:.2f} s)" if result.success else "") + (
            "; " + "; ".join(notes) if notes else "")
        self.affordance_pub.publish(response.affordance)
        self.markers.publish(grasp_markers(result.grasps, self.planner.hand, self.frame, stamp))
        return response

    def _plan(self, request) -> tuple[PlanResult, list[str]]:
        watch = Stopwatch()
        lap = watch.lap
        notes: list[str] = []
        msg = self.latest.cloud_for(request.cloud)
        if msg.header.frame_id and msg.header.frame_id != self.frame:
            raise PlanningError(f"the cloud is in frame {msg.header.frame_id!r}; this planner works in "
                                f"{self.frame!r} (transform the cloud or set world_frame)")
        points, limits = self.planner.prepare_cloud(cloud_points(msg))
        lap("prepare")
        count = request.num_grasps or self.planner.config.num_grasps
        if count > 256:
            raise PlanningError(f"num_grasps must be at most 256, got {count}")
        if request.command.strip():
            reply = self._call(self.intention, ParseIntention.Request(command=request.command, image=request.image))
            if reply is None:
                notes.append("intention service not up: parsed in-process")
                instruction = self.planner.instruction_for(None, request.command, image=optional_image(request.image))
            elif not reply.success:
                raise PlanningError(f"intention: {reply.message}")
            else:
                instruction = self.planner.instruction_for(instruction_from_msg(reply.instruction), None)
        else:
            instruction = self.planner.instruction_for(instruction_from_msg(request.instruction), None)
        limits += self.planner.category_notes(instruction)
        lap("intention")
        cloud_msg = affordance_cloud(points, points[:, 0] * 0, self.frame)
        reply = self._call(self.affordance, GenerateAffordance.Request(instruction=instruction_to_msg(instruction),
                                                                      cloud=cloud_msg))
        with self.lock:
            if reply is None:
                notes.append("affordance service not up: predicted in-process")
                affordance, fixtures = self.planner.affordance_and_notes(points, instruction)
                limits += fixtures
            elif not reply.success:
                raise PlanningError(f"affordance: {reply.message}")
            else:
                points, affordance = affordance_from_cloud(reply.affordance)
                # what this node's gate sees there (the service's too, where both nodes have the same fixtures)
                limits += self.planner.fixture_notes(points, None)
            lap("afm")
            result = PlanResult(instruction, points, affordance, [], watch.timings, limitations=limits)
            return self.planner.grasps_for(result, count, watch, self._arm_start(notes)), notes


def main(args: list[str] | None = None) -> int:
    return run_node(GraspGenerationNode, args, threads=4)
