"""`afforddex view --live`: the web viewer fed by the topics: the latest /afforddex/affordance cloud and the
latest /afforddex/grasp_markers (each grasp's hand points), both latched, so a viewer started late still
shows the last plan."""

from __future__ import annotations

import threading

import numpy as np
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import PointCloud2
from visualization_msgs.msg import Marker, MarkerArray

from afforddex_core.viewer.plan_file import live_view
from afforddex_core.viewer.scene import PlanScene
from afforddex_ros.guard import guarded
from afforddex_ros.planner_msgs import affordance_from_cloud

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


class LiveViewer(Node):
    def __init__(self, scene: PlanScene, affordance_topic: str = "/afforddex/affordance",
                 markers_topic: str = "/afforddex/grasp_markers") -> None:
        super().__init__("afforddex_viewer")
        self.scene = scene
        self.lock = threading.Lock()
        self.cloud: tuple[np.ndarray, np.ndarray] | None = None
        self.hands: list[np.ndarray] = []
        self.create_subscription(PointCloud2, affordance_topic, guarded(self, affordance_topic, self._on_cloud), LATCHED)
        self.create_subscription(MarkerArray, markers_topic, guarded(self, markers_topic, self._on_markers), LATCHED)

    def _on_cloud(self, msg: PointCloud2) -> None:
        points, affordance = affordance_from_cloud(msg)
        with self.lock:
            self.cloud = points, affordance
        self._refresh()

    def _on_markers(self, msg: MarkerArray) -> None:
        hands = [np.array([(p.x, p.y, p.z) for p in m.points], dtype=np.float32) for m in msg.markers
                 if m.action == Marker.ADD and m.points]
        with self.lock:
            self.hands = hands
        self._refresh()

    def _refresh(self) -> None:
        with self.lock:
            if self.cloud is None:
                return
            view = live_view(*self.cloud, self.hands, "live: /afforddex/affordance and /afforddex/grasp_markers")
        self.scene.show(view)
