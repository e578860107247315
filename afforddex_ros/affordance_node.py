"""Node `affordance`: the GenerateAffordance service (AFM) and the latest map as a PointCloud2.

Service    /afforddex/generate_affordance (afforddex_msgs/srv/GenerateAffordance): an Instruction and a
           cloud (empty: the latest /afforddex/scene_cloud, waited for up to cloud_wait_s if none has come
           yet) -> the cloud used with a float32 field `affordance` (0..1), or success false with the reason.
Publishes  /afforddex/affordance (PointCloud2 x y z affordance, transient local).
"""

from __future__ import annotations

import dataclasses
import threading

from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import PointCloud2

from afforddex_core.planner import GraspPlanner, PlannerConfig, PlanningError
from afforddex_msgs.srv import GenerateAffordance
from afforddex_ros.instruction_conversions import instruction_from_msg
from afforddex_ros.latest_cloud import LatestCloud, declare_cloud_wait
from afforddex_ros.node_main import run_node
from afforddex_ros.params import declare
from afforddex_ros.planner_msgs import affordance_cloud, cloud_points

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


class AffordanceNode(Node):
    def __init__(self) -> None:
        super().__init__("affordance")
        afm = declare(self, "afm_checkpoint", "", "AFM checkpoint (empty: the shipped LEAP / Open Set A model)")
        gfm = declare(self, "gfm_checkpoint", "", "GFM checkpoint (empty: the shipped model)")
        steps = declare(self, "afm_steps", 10, "Euler steps of the affordance flow", low=1, high=1000)
        points = declare(self, "points", 4096, "Cloud points the model sees (farthest-point sampled)",
                         low=256, high=65536)
        service = declare(self, "service_name", "/afforddex/generate_affordance", "GenerateAffordance service")
        cloud_topic = declare(self, "scene_cloud_topic", "/afforddex/scene_cloud", "Latest fused scene cloud")
        out_topic = declare(self, "affordance_topic", "/afforddex/affordance", "Latest affordance cloud")
        self.frame = declare(self, "world_frame", "world", "The frame clouds must be in (z up)")
        table_z = declare(self, "table_top_z", 0.0, "z of the table top in world_frame (m): the AFM's known fixtures "
                          "stand on it", low=-10.0, high=10.0)
        fixtures = declare(self, "fixtures", "", "Known fixtures whose points get no affordance: all, none or some of "
                           "base,holder,stand (empty: the AFM file's)")
        cfg = PlannerConfig(afm_steps=steps, afm_points=points, fixtures=fixtures or None)
        cfg = dataclasses.replace(cfg, optimize=dataclasses.replace(cfg.optimize, table_z=table_z))
        self.planner = GraspPlanner(afm or None, gfm or None, cfg)
        self.lock = threading.Lock()
        self.latest = LatestCloud(declare_cloud_wait(self))
        group = ReentrantCallbackGroup()
        self.create_subscription(PointCloud2, cloud_topic, self._on_cloud, LATCHED, callback_group=group)
        self.pub = self.create_publisher(PointCloud2, out_topic, LATCHED)
        self.create_service(GenerateAffordance, service, self.on_generate, callback_group=group)
        self.get_logger().info(f"affordance ready: service {service}, AFM {self.planner.afm_meta['train_config']['split']}"
                               f" ({steps} steps, {points} points)")

    def _on_cloud(self, msg: PointCloud2) -> None:
        self.latest.put(msg)

    def on_generate(self, request, response):
        try:
            msg = self.latest.cloud_for(request.cloud)
            if msg.header.frame_id and msg.header.frame_id != self.frame:
                raise PlanningError(f"the cloud is in frame {msg.header.frame_id!r}; this node works in "
                                    f"{self.frame!r} (transform the cloud or set world_frame)")
            points, notes = self.planner.prepare_cloud(cloud_points(msg))
            instruction = self.planner.instruction_for(instruction_from_msg(request.instruction), None)
            with self.lock:
                affordance, fixtures = self.planner.affordance_and_notes(points, instruction)
            notes += fixtures
        except (PlanningError, ValueError) as err:
            response.success, response.message = False, str(err)
            self.get_logger().warning(f"GenerateAffordance refused: {err}")
            return response
        except Exception as err:  # never let one request take the node down
            response.success, response.message = False, f"internal error: {type(err).__name__}: {err}"
            self.get_logger().error(response.message)
            return response
        response.affordance = affordance_cloud(points, affordance, msg.header.frame_id or "world", msg.header.stamp)
        response.success = True
        notes += [] if affordance.max() >= self.planner.config.min_affordance else [
            f"highest affordance {affordance.max():.2f}: nothing in the cloud matches well"]
        response.message = f"affordance for '{instruction.sentence}' on {len(points)} points" + (
            "; " + "; ".join(notes) if notes else "")
        self.pub.publish(response.affordance)
        return response


def main(args: list[str] | None = None) -> int:
    return run_node(AffordanceNode, args, threads=2)
