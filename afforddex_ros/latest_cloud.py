"""The latest scene cloud a node has received, for requests that bring none.

A client that has seen the fused cloud and calls a service at once can be quicker than the node's own
subscription callback (another process, another executor thread), so a request may wait a little for the first
cloud instead of being refused at once.
"""

from __future__ import annotations

import threading

from rclpy.node import Node
from sensor_msgs.msg import PointCloud2

from afforddex_ros.params import declare


class LatestCloud:
    def __init__(self) -> None:
        self._msg: PointCloud2 | None = None
        self._arrived = threading.Event()

    def put(self, msg: PointCloud2) -> None:
        self._msg = msg
        self._arrived.set()

    def get(self, wait_s: float) -> PointCloud2 | None:
        """The latest cloud, waiting up to `wait_s` for the first one; None if none came."""
        self._arrived.wait(timeout=max(wait_s, 0.0))
        return self._msg


def declare_cloud_wait(node: Node) -> float:
    """The node's `cloud_wait_s` parameter (s): how long a request without a cloud waits for the first one."""
    return declare(node, "cloud_wait_s", 5.0, "How long a request without a cloud waits for the first scene cloud "
                   "(s)", low=0.0, high=60.0)
