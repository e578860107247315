"""Test isolation for ROS: localhost-only discovery, a domain of our own, temporary logs.

The environment is set at import, before any rclpy.init, so the test process
and every node process it starts (they inherit os.environ) share it.
"""

from __future__ import annotations

import os
import tempfile

from cpu_share import cpu_threads
from domain_coordinator import domain_id

_DOMAIN = domain_id()
os.environ["ROS_DOMAIN_ID"] = str(_DOMAIN.__enter__())  # held (a locked port) for the whole run
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.pop("ROS_STATIC_PEERS", None)
os.environ["ROS_LOG_DIR"] = tempfile.mkdtemp(prefix="afforddex_test_roslog_")
os.environ.setdefault("RCUTILS_COLORIZED_OUTPUT", "0")
if "PYTEST_XDIST_WORKER" in os.environ:  # a worker's share, read by torch at its import here and in node processes
    os.environ["OMP_NUM_THREADS"] = str(cpu_threads())

pytest_plugins = ["ros_fixtures"]


def pytest_sessionfinish(session, exitstatus) -> None:
    _DOMAIN.__exit__(None, None, None)


def pytest_report_header(config) -> str:
    return f"ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} discovery=LOCALHOST log={os.environ['ROS_LOG_DIR']}"

