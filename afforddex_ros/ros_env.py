"""Keep test and demo ROS traffic on this machine, away from any real robot."""

from __future__ import annotations

import os
import tempfile


def isolated_ros_env(domain_id: int | None = None, base: dict[str, str] | None = None) -> dict[str, str]:
    """An environment with discovery on localhost only, its own domain and a temporary log dir.

    The mock drivers publish on the real drivers' topics; on a shared network
    a demo must never reach a real arm, so it runs isolated unless told otherwise.
    """
    env = dict(os.environ if base is None else base)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.pop("ROS_STATIC_PEERS", None)
    env["ROS_DOMAIN_ID"] = str(domain_id if domain_id is not None else 100 + os.getpid() % 100)
    env.setdefault("ROS_LOG_DIR", tempfile.mkdtemp(prefix="afforddex_roslog_"))
    return env
