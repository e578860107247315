"""The latest scene cloud a node has received, for requests that bring none.

A client that has seen the fused cloud and calls a service at once can be quicker than the node's own
subscription callback (another process, another executor thread), so a request may wait a little for the first
cloud instead of being refused at once.
"""

from __future__ import annotations

import threading

from rclpy.node import Node
from sensor_msgs.msg import PointCloud2

from afforddex_core.planner import PlanningError
from afforddex_ros.params import declare

CLOUD_WAIT_S = 5.0  # the nodes' default `cloud_wait_s`


class LatestCloud:
    def __init__(self, wait_s: float = CLOUD_WAIT_S) -> None:
        self.wait_s = wait_s
        self._msg: PointCloud2 | None = None
        self._arrived = threading.Event()

    def put(self, msg: PointCloud2) -> None:
        self._msg = msg
        self._arrived.set()

    def get(self, wait_s: float) -> PointCloud2 | None:
        """The latest cloud, waiting up to `wait_s` for the first one; None if none came."""
        self._arrived.wait(timeout=max(wait_s, 0.0))
        return self._msg

    def cloud_for(self, request_cloud: PointCloud2) -> PointCloud2:
        """The request's cloud, or when it is empty the latest one (waiting up to `wait_s` for the first);
        PlanningError when there is none."""
        if request_cloud.width * request_cloud.height > 0:
            return request_cloud
        msg = self.get(self.wait_s)
        if msg is None:
            raise PlanningError("the request has no cloud and no scene cloud has been received yet "
                                f"(waited {self.wait_s:g} s)")
        return msg


def declare_cloud_wait(node: Node) -> float:
    """The node's `cloud_wait_s` parameter (s): how long a request without a cloud waits for the first one."""
    return declare(node, "cloud_wait_s", CLOUD_WAIT_S, "How long a request without a cloud waits for the first "
                   "scene cloud (s)", low=0.0, high=60.0)
