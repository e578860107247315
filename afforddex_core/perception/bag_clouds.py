"""The scene cloud of a recorded bag: the last sensor_msgs/PointCloud2 on a topic, for planning offline on what a
robot recorded (`afforddex record BAG --topic /afforddex/scene_cloud`, then `afforddex plan --cloud BAG`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from afforddex_core.perception.bags import TYPESTORE, BagError, open_bag, read_messages
from afforddex_core.perception.cloud_layout import cloud_columns

SCENE_CLOUD_TOPIC = "/afforddex/scene_cloud"
POINTCLOUD2 = "sensor_msgs/msg/PointCloud2"


def cloud_topic_of(path: Path, topic: str | None = None) -> str:
    """`topic` if the bag has it as a PointCloud2 topic; else the scene-cloud topic, or the bag's only PointCloud2
    topic; a BagError names the choices when there is none or no one."""
    reader = open_bag(path)
    try:
        types = {c.topic: c.msgtype for c in reader.connections}
    finally:
        reader.close()
    clouds = sorted(t for t, m in types.items() if m == POINTCLOUD2)
    if topic is not None:
        if types.get(topic) != POINTCLOUD2:
            raise BagError(f"{path} has no PointCloud2 topic {topic}; its PointCloud2 topics: {clouds or 'none'}")
        return topic
    if SCENE_CLOUD_TOPIC in clouds:
        return SCENE_CLOUD_TOPIC
    if len(clouds) == 1:
        return clouds[0]
    if not clouds:
        raise BagError(f"{path} has no PointCloud2 topic (its topics: {sorted(types) or 'none'}); record "
                       f"{SCENE_CLOUD_TOPIC}, or replay the bag's frames into cloud_fusion")
    raise BagError(f"{path} has several PointCloud2 topics, {clouds}: name one")


def last_bag_cloud(path: str | Path, topic: str | None = None) -> np.ndarray:
    """(N, 3) float32 x y z of the last cloud on the bag's cloud topic (`cloud_topic_of`)."""
    path = Path(path)
    chosen = cloud_topic_of(path, topic)
    last = None
    for _, msgtype, _, raw in read_messages(path, [chosen]):
        last = (msgtype, raw)
    if last is None:
        raise BagError(f"{path}: {chosen} has no messages")
    try:
        msg = TYPESTORE.deserialize_cdr(last[1], last[0])
        return cloud_columns(msg, ["x", "y", "z"])
    except ValueError as exc:
        raise BagError(f"{path}: the last cloud on {chosen} does not read: {exc}") from exc
