"""afforddex_msgs/DexGrasp <-> the planner's GraspGoal (and grasp files)."""

from __future__ import annotations

import numpy as np

from afforddex_core.arm.grasp_plan import GraspGoal
from afforddex_core.perception.ros_formats import matrix_to_pose, pose_to_matrix
from afforddex_core.robots.leap_hand import LEAP_HAND
from afforddex_msgs.msg import DexGrasp as DexGraspMsg

HAND_NAME = "leap_right"


class GraspMessageError(ValueError):
    pass


def goal_from_msg(msg: DexGraspMsg, world_frame: str = "world") -> GraspGoal:
    if msg.hand_name and msg.hand_name != HAND_NAME:
        raise GraspMessageError(f"this dispatcher drives the {HAND_NAME} hand, not {msg.hand_name!r}")
    if msg.header.frame_id and msg.header.frame_id != world_frame:
        raise GraspMessageError(f"the grasp is in frame {msg.header.frame_id!r}; expected {world_frame!r}")
    p, q = msg.wrist_pose.position, msg.wrist_pose.orientation
    try:
        palm = pose_to_matrix((p.x, p.y, p.z), (q.x, q.y, q.z, q.w))
    except ValueError as err:
        raise GraspMessageError(f"wrist_pose: {err}") from err
    names = list(msg.joint_names) or list(LEAP_HAND.names)
    if sorted(names) != sorted(LEAP_HAND.names):
        raise GraspMessageError(f"joint_names must be the 16 LEAP joints, got {names}")
    order = [names.index(n) for n in LEAP_HAND.names]

    def joints(values, what: str) -> np.ndarray | None:
        arr = np.asarray(values, dtype=float)
        if arr.size == 0:
            return None
        if arr.shape != (16,) or not np.all(np.isfinite(arr)):
            raise GraspMessageError(f"{what} must be 16 finite values, got {arr.size}")
        return arr[order]

    hand = joints(msg.joint_positions, "joint_positions")
    if hand is None:
        raise GraspMessageError("joint_positions are empty")
    return GraspGoal(palm, hand, joints(msg.pregrasp_joint_positions, "pregrasp_joint_positions"))


def goal_to_msg(goal: GraspGoal, frame: str = "world") -> DexGraspMsg:
    msg = DexGraspMsg(hand_name=HAND_NAME, joint_names=list(LEAP_HAND.names))
    msg.header.frame_id = frame
    (x, y, z), (qx, qy, qz, qw) = matrix_to_pose(goal.world_from_palm)
    msg.wrist_pose.position.x, msg.wrist_pose.position.y, msg.wrist_pose.position.z = x, y, z
    o = msg.wrist_pose.orientation
    o.x, o.y, o.z, o.w = qx, qy, qz, qw
    msg.joint_positions = [float(v) for v in goal.hand_q]
    if goal.pregrasp_q is not None:
        msg.pregrasp_joint_positions = [float(v) for v in goal.pregrasp_q]
    return msg
