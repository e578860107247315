"""Instruction <-> afforddex_msgs/Instruction, and the optional inputs of ParseIntention."""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import PoseStamped, Vector3
from sensor_msgs.msg import Image

from afforddex_core.intention.instruction import Instruction
from afforddex_core.perception.ros_formats import decode_rgb, pose_to_matrix
from afforddex_msgs.msg import Instruction as InstructionMsg


def instruction_to_msg(ins: Instruction) -> InstructionMsg:
    x, y, z = ins.direction_world
    return InstructionMsg(
        category=ins.category, intention=ins.intention, part=ins.part, direction=ins.direction,
        direction_view=ins.direction_view, direction_world=Vector3(x=float(x), y=float(y), z=float(z)),
        sentence=ins.sentence, confidence=float(ins.confidence), source=ins.source, note=ins.note,
    )


def instruction_from_msg(msg: InstructionMsg) -> Instruction:
    v = msg.direction_world
    return Instruction(
        category=msg.category or "unknown", intention=msg.intention or "unknown", part=msg.part or "unknown",
        direction=msg.direction, direction_view=msg.direction_view, direction_world=(v.x, v.y, v.z),
        sentence=msg.sentence, confidence=float(msg.confidence), source=msg.source or "rule", note=msg.note,
    )


def optional_image(msg: Image) -> np.ndarray | None:
    """The request's RGB image, or None when it is absent (width or height 0)."""
    if msg.width == 0 or msg.height == 0:
        return None
    return decode_rgb(msg.encoding, msg.height, msg.width, msg.step, msg.data)


def optional_camera_pose(msg: PoseStamped) -> np.ndarray | None:
    """world_from_camera, or None when the pose is absent (empty header.frame_id)."""
    if not msg.header.frame_id:
        return None
    p, q = msg.pose.position, msg.pose.orientation
    return pose_to_matrix((p.x, p.y, p.z), (q.x, q.y, q.z, q.w))
