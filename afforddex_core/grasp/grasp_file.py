"""Grasp files (JSON): a LEAP grasp in the world frame, optionally with the primitive it grasps.

    {"hand": "leap_right", "frame": "world",
     "wrist_pose": {"position": [x, y, z], "quaternion_wxyz": [w, x, y, z]},
     "joint_names": [16 LEAP joints], "joint_positions": [16 rad, model convention],
     "pregrasp_joint_positions": [16 rad] (optional),
     "object": {"kind": "cylinder", "size": [0.04, 0.08], "xy": [0, 0], "mass": 0.15} (optional)}
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from afforddex_core.arm.grasp_plan import GraspGoal
from afforddex_core.geometry.rotations import matrix_to_quat, quat_to_matrix, transform
from afforddex_core.robots.leap_hand import LEAP_HAND
from afforddex_core.sim.objects import SimObject


class GraspFileError(ValueError):
    pass


def save_grasp(path: str | Path, goal: GraspGoal, obj: SimObject | None = None) -> None:
    data = {
        "hand": "leap_right", "frame": "world",
        "wrist_pose": {"position": [float(v) for v in goal.world_from_palm[:3, 3]],
                       "quaternion_wxyz": [float(v) for v in matrix_to_quat(goal.world_from_palm[:3, :3])]},
        "joint_names": list(LEAP_HAND.names),
        "joint_positions": [float(v) for v in goal.hand_q],
    }
    if goal.pregrasp_q is not None:
        data["pregrasp_joint_positions"] = [float(v) for v in goal.pregrasp_q]
    if obj is not None:
        data["object"] = {"kind": obj.kind, "size": list(obj.size), "xy": list(obj.xy), "mass": obj.mass}
    Path(path).write_text(json.dumps(data, indent=2) + "\n")


def load_grasp(path: str | Path) -> tuple[GraspGoal, SimObject | None]:
    try:
        data = json.loads(Path(path).read_text())
        if data.get("hand", "leap_right") != "leap_right":
            raise GraspFileError(f"hand {data.get('hand')!r}: only leap_right grasps can be executed")
        pose = data["wrist_pose"]
        q = np.asarray(pose["quaternion_wxyz"], dtype=float)
        if q.shape != (4,) or not np.isfinite(q).all() or np.linalg.norm(q) < 1e-9:
            raise GraspFileError("wrist_pose.quaternion_wxyz must be 4 finite values, not all zero")
        palm = transform(quat_to_matrix(q / np.linalg.norm(q)), np.asarray(pose["position"], dtype=float))
        names = list(data.get("joint_names", LEAP_HAND.names))
        if sorted(names) != sorted(LEAP_HAND.names):
            raise GraspFileError(f"joint_names must be the 16 LEAP joints, got {names}")
        order = [names.index(n) for n in LEAP_HAND.names]
        hand = np.asarray(data["joint_positions"], dtype=float)[order]
        pre = data.get("pregrasp_joint_positions")
        pre_q = np.asarray(pre, dtype=float)[order] if pre is not None else None
        obj = None
        if "object" in data:
            o = data["object"]
            obj = SimObject(o["kind"], tuple(o["size"]), tuple(o.get("xy", (0.0, 0.0))), mass=float(o.get("mass", 0.15)))
        return GraspGoal(palm, hand, pre_q), obj
    except GraspFileError:
        raise
    except (OSError, json.JSONDecodeError, KeyError, TypeError, ValueError, IndexError) as err:
        raise GraspFileError(f"{path}: not a usable grasp file ({type(err).__name__}: {err})") from err
