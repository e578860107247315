"""A request without a cloud waits for the node's first scene cloud instead of being refused at once."""

from __future__ import annotations

import threading
import time

from sensor_msgs.msg import PointCloud2

from afforddex_ros.latest_cloud import LatestCloud


def test_a_request_waits_for_the_first_cloud_that_comes_while_it_waits():
    latest, msg = LatestCloud(), PointCloud2(width=3, height=1)
    threading.Timer(0.2, latest.put, (msg,)).start()
    start = time.monotonic()
    assert latest.get(30.0) is msg
    assert time.monotonic() - start < 30.0  # it returned when the cloud came, not at the end of the wait


def test_no_cloud_is_none_after_the_wait_and_the_latest_is_returned_at_once():
    latest = LatestCloud()
    assert latest.get(0.05) is None
    first, second = PointCloud2(width=1, height=1), PointCloud2(width=2, height=1)
    latest.put(first)
    latest.put(second)
    assert latest.get(0.0) is second
