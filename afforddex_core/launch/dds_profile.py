"""Pick the Fast DDS profile the nodes run with, unless the user set one.

Depth images and clouds are 0.5-2 MB; Fast DDS's default shared-memory segment is too
small for them, so they would go over fragmented UDP, where one lost fragment waits for
the next reliability heartbeat. Our profiles give shared memory a 32 MB segment.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from afforddex_core.resources import share_path

PROFILE_VAR = "FASTDDS_DEFAULT_PROFILES_FILE"


def default_profile(env: Mapping[str, str]) -> Path:
    """The profile for this environment: loopback-only UDP when discovery is limited to localhost."""
    local = env.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "").upper() == "LOCALHOST"
    return share_path("params/fastdds_large_data_localhost.xml" if local else "params/fastdds_large_data.xml")


def with_dds_profile(env: Mapping[str, str]) -> dict[str, str]:
    """`env` plus our profile, unless it already names one."""
    out = dict(env)
    if not out.get(PROFILE_VAR):
        out[PROFILE_VAR] = str(default_profile(out))
    return out
