"""rosbag2 (MCAP) bags of wrist depth frames: write, read back as CameraFrames, the demo bag.

Topics (defaults): depth Image (16UC1 mm) and CameraInfo of the depth camera, its optical
pose in the world (PoseStamped), the arm's /joint_states, one RGB Image, the command String.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from afforddex_core import input_limits
from afforddex_core.input_limits import check_size
from afforddex_core.perception.camera import CameraFrame, Intrinsics
from afforddex_core.perception.ros_formats import (
    FrameError,
    decode_depth,
    encode_depth_16uc1,
    intrinsics_from_camera_info,
    matrix_to_pose,
    pose_to_matrix,
)

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
T = TYPESTORE.types


@dataclass(frozen=True)
class Topics:
    depth: str = "/camera/depth/image_raw"
    info: str = "/camera/depth/camera_info"
    pose: str = "/camera/depth/pose"
    joints: str = "/joint_states"
    rgb: str = "/camera/color/image_raw"
    command: str = "/afforddex/command"


class BagError(ValueError):
    """The file is not a readable rosbag2 bag, or lacks what was asked of it."""


def _stamp(t: float):
    sec = int(t)
    return T["builtin_interfaces/msg/Time"](sec=sec, nanosec=int(round((t - sec) * 1e9)))


def _header(t: float, frame: str):
    return T["std_msgs/msg/Header"](stamp=_stamp(t), frame_id=frame)


class FrameBagWriter:
    """Write frames, poses, joint states and a command to an MCAP bag."""

    def __init__(self, path: str | Path, topics: Topics = Topics()) -> None:
        self.path, self.topics = Path(path), topics
        if self.path.exists():
            raise BagError(f"{self.path} exists; rosbag2 writes a new folder")
        self.writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        self._conns: dict[str, object] = {}

    def _write(self, topic: str, msg, t: float) -> None:
        if topic not in self._conns:
            self._conns[topic] = self.writer.add_connection(topic, msg.__msgtype__, typestore=TYPESTORE)
        self.writer.write(self._conns[topic], int(round(t * 1e9)), TYPESTORE.serialize_cdr(msg, msg.__msgtype__))

    def depth(self, frame: CameraFrame, optical_frame: str = "camera_depth_optical_frame") -> None:
        h, w, step, data = encode_depth_16uc1(frame.depth)
        img = T["sensor_msgs/msg/Image"](header=_header(frame.stamp, optical_frame), height=h, width=w,
                                         encoding="16UC1", is_bigendian=0, step=step,
                                         data=np.frombuffer(data, np.uint8))
        k = frame.intrinsics
        info = T["sensor_msgs/msg/CameraInfo"](
            header=_header(frame.stamp, optical_frame), height=k.height, width=k.width, distortion_model="plumb_bob",
            d=np.zeros(5), k=k.matrix.reshape(-1), r=np.eye(3).reshape(-1),
            p=np.c_[k.matrix, np.zeros(3)].reshape(-1), binning_x=0, binning_y=0,
            roi=T["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False))
        self._write(self.topics.info, info, frame.stamp)
        self._write(self.topics.depth, img, frame.stamp)

    def rgb(self, image: np.ndarray, t: float, optical_frame: str = "camera_color_optical_frame") -> None:
        h, w, _ = image.shape
        img = T["sensor_msgs/msg/Image"](header=_header(t, optical_frame), height=h, width=w, encoding="rgb8",
                                         is_bigendian=0, step=3 * w, data=np.ascontiguousarray(image).reshape(-1))
        self._write(self.topics.rgb, img, t)

    def pose(self, world_from_camera: np.ndarray, t: float, frame: str = "world") -> None:
        (px, py, pz), (qx, qy, qz, qw) = matrix_to_pose(world_from_camera)
        msg = T["geometry_msgs/msg/PoseStamped"](header=_header(t, frame), pose=T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=px, y=py, z=pz),
            orientation=T["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw)))
        self._write(self.topics.pose, msg, t)

    def joints(self, names, positions, t: float) -> None:
        msg = T["sensor_msgs/msg/JointState"](header=_header(t, ""), name=list(names),
                                              position=np.asarray(positions, float), velocity=np.zeros(0),
                                              effort=np.zeros(0))
        self._write(self.topics.joints, msg, t)

    def command(self, text: str, t: float) -> None:
        self._write(self.topics.command, T["std_msgs/msg/String"](data=text), t)

    def close(self) -> None:
        self.writer.close()

    def __enter__(self) -> FrameBagWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def open_bag(path: str | Path) -> Reader:
    path = Path(path)
    if not path.exists():
        raise BagError(f"{path} does not exist")
    check_size(path, input_limits.MAX_BAG_BYTES, "bag", BagError)
    try:
        reader = Reader(path)
        reader.open()
    except Exception as exc:  # rosbags raises several types for unreadable input
        hint = ""
        if path.is_dir() and not (path / "metadata.yaml").exists() and any(path.glob("*.mcap")):
            hint = f"; it looks like a recording that was never closed: `afforddex recover-bag {path}` copies its messages to a new bag"
        raise BagError(f"{path} is not a readable rosbag2 bag: {exc}{hint}") from exc
    return reader


def read_messages(path: str | Path, topics: list[str] | None = None):
    """(topic, msgtype, timestamp_ns, raw CDR bytes) for every message, in time order."""
    reader = open_bag(path)
    try:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        for conn, t, raw in reader.messages(connections=conns):
            yield conn.topic, conn.msgtype, t, raw
    except BagError:
        raise
    except Exception as exc:
        raise BagError(f"{path} is truncated or corrupt: {exc}") from exc
    finally:
        reader.close()


def read_frames(path: str | Path, topics: Topics = Topics()) -> list[CameraFrame]:
    """The bag's depth frames with their camera info and the pose of the same stamp."""
    infos, poses, depths = {}, {}, []
    for topic, msgtype, _, raw in read_messages(path, [topics.depth, topics.info, topics.pose]):
        msg = TYPESTORE.deserialize_cdr(raw, msgtype)
        t = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        if topic == topics.info:
            infos[t] = intrinsics_from_camera_info(msg.width, msg.height, msg.k)
        elif topic == topics.pose:
            p = msg.pose
            poses[t] = pose_to_matrix((p.position.x, p.position.y, p.position.z),
                                      (p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w))
        else:
            depths.append((t, msg))
    frames = []
    for t, msg in depths:
        if t not in infos or t not in poses:
            raise BagError(f"{path}: depth frame at {t:.3f} s has no camera info or pose of the same stamp")
        depth = decode_depth(msg.encoding, msg.height, msg.width, msg.step, msg.data, bool(msg.is_bigendian))
        frames.append(CameraFrame(depth, infos[t], poses[t], stamp=t, frame_id=msg.header.frame_id))
    if not frames:
        raise BagError(f"{path} has no depth frames on {topics.depth}")
    return frames


__all__ = ["BagError", "FrameBagWriter", "FrameError", "Intrinsics", "Topics", "open_bag", "read_frames",
           "read_messages"]
