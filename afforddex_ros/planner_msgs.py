"""Planner results <-> messages: DexGrasp, the affordance PointCloud2, RViz markers of the grasps."""

from __future__ import annotations

import numpy as np
import torch
from geometry_msgs.msg import Point
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from afforddex_core.hand.model import HandModel
from afforddex_core.perception.ros_formats import matrix_to_pose
from afforddex_core.planner import PlannedGrasp
from afforddex_core.viewer.colours import affordance_colours
from afforddex_msgs.msg import DexGrasp as DexGraspMsg
from afforddex_ros.pointcloud import from_pointcloud2, to_pointcloud2


def cloud_points(msg: PointCloud2) -> np.ndarray:
    """(N, 3) x y z of a cloud; raises ValueError on a bad layout."""
    return from_pointcloud2(msg, ["x", "y", "z"])


def packed_rgb(affordance: np.ndarray) -> np.ndarray:
    """(N,) float32 whose bytes are 0x00RRGGBB of the affordance's inferno colour: RViz's RGB8 field."""
    rgb = affordance_colours(np.asarray(affordance, dtype=np.float32)).astype(np.uint32)
    return ((rgb[:, 0] << 16) | (rgb[:, 1] << 8) | rgb[:, 2]).view(np.float32)


def affordance_cloud(points: np.ndarray, affordance: np.ndarray, frame: str, stamp=None) -> PointCloud2:
    """x y z, the affordance, and `rgb` (its inferno colour, for RViz's RGB8 colour transformer)."""
    return to_pointcloud2({"xyz": points, "affordance": affordance, "rgb": packed_rgb(affordance)}, frame, stamp)


def affordance_from_cloud(msg: PointCloud2) -> tuple[np.ndarray, np.ndarray]:
    cols = from_pointcloud2(msg, ["x", "y", "z", "affordance"])
    return cols[:, :3], cols[:, 3]


def grasp_to_msg(g: PlannedGrasp, frame: str) -> DexGraspMsg:
    msg = DexGraspMsg(hand_name=g.grasp.hand, joint_names=list(g.grasp.joint_names))
    msg.header.frame_id = frame
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = g.grasp.rotation, g.grasp.translation
    (x, y, z), (qx, qy, qz, qw) = matrix_to_pose(pose)
    msg.wrist_pose.position.x, msg.wrist_pose.position.y, msg.wrist_pose.position.z = x, y, z
    o = msg.wrist_pose.orientation
    o.x, o.y, o.z, o.w = qx, qy, qz, qw
    msg.joint_positions = [float(v) for v in g.grasp.joints]
    msg.pregrasp_joint_positions = [float(v) for v in g.pregrasp_joints]
    msg.score, msg.max_penetration, msg.affordance_contact = g.score, g.max_penetration, g.affordance_contact
    msg.execution = (DexGraspMsg.EXECUTION_UNCHECKED if g.reachable is None
                     else DexGraspMsg.EXECUTION_OK if g.reachable else DexGraspMsg.EXECUTION_REFUSED)
    msg.execution_note = g.execution_note if g.reachable is False else ""
    return msg


def grasp_markers(grasps: list[PlannedGrasp], hand: HandModel, frame: str, stamp, namespace: str = "grasps"
                  ) -> MarkerArray:
    """One SPHERE_LIST of hand surface samples per grasp (best green, the rest fading to grey), and a
    DELETEALL first so that an earlier, longer list disappears."""
    out = MarkerArray(markers=[Marker(action=Marker.DELETEALL, ns=namespace)])
    out.markers[0].header.frame_id = frame
    if not grasps:
        return out
    with torch.no_grad():
        rot = torch.tensor(np.stack([g.grasp.rotation for g in grasps]), dtype=hand.dtype)
        trans = torch.tensor(np.stack([g.grasp.translation for g in grasps]), dtype=hand.dtype)
        q = torch.tensor(np.stack([g.grasp.joints for g in grasps]), dtype=hand.dtype)
        surface = hand.surface_points(hand.forward(rot, trans, q))[0].numpy()
    for i, pts in enumerate(surface):
        m = Marker(ns=namespace, id=i, type=Marker.SPHERE_LIST, action=Marker.ADD)
        m.header.frame_id, m.header.stamp = frame, stamp
        m.pose.orientation.w = 1.0
        m.scale.x = m.scale.y = m.scale.z = 0.004
        fade = i / max(len(grasps) - 1, 1)
        m.color = ColorRGBA(r=0.2 + 0.5 * fade, g=0.8 - 0.3 * fade, b=0.2 + 0.5 * fade, a=1.0 if i == 0 else 0.4)
        m.points = [Point(x=float(x), y=float(y), z=float(z)) for x, y, z in pts[::4]]
        out.markers.append(m)
    return out
