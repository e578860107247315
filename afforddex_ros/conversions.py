"""Message <-> core type conversions shared by the nodes."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from builtin_interfaces.msg import Duration, Time
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg

from afforddex_core.control.trajectory import JointTrajectory, TrajectoryPoint


def duration_to_s(d: Duration) -> float:
    return float(d.sec) + 1e-9 * float(d.nanosec)


def s_to_duration(seconds: float) -> Duration:
    sec = int(seconds // 1)
    return Duration(sec=sec, nanosec=int(round((seconds - sec) * 1e9)) % 1_000_000_000)


def time_to_s(t: Time) -> float:
    return float(t.sec) + 1e-9 * float(t.nanosec)


def named_joint_values(msg: JointState, names: Sequence[str], field: str = "position") -> np.ndarray:
    """(len(names),) float values of the named joints from a JointState's `field` (position, velocity or
    effort), in the order of `names`; ValueError when a joint is missing or the field is too short for it."""
    order = list(msg.name)
    values = getattr(msg, field)
    try:
        return np.array([values[order.index(n)] for n in names], dtype=float)
    except (ValueError, IndexError) as err:
        raise ValueError(f"the JointState's {field} lacks joints of {list(names)} ({err})") from err


def trajectory_from_msg(msg: JointTrajectoryMsg) -> JointTrajectory:
    return JointTrajectory(
        joint_names=list(msg.joint_names),
        points=[
            TrajectoryPoint(
                time=duration_to_s(p.time_from_start),
                positions=list(p.positions),
                velocities=list(p.velocities),
                accelerations=list(p.accelerations),
            )
            for p in msg.points
        ],
    )
