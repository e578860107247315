"""Planning offline on a recorded bag: `read_cloud` of a bag folder is its last PointCloud2 on the scene-cloud topic
(or the one named, or the only one), whatever float type its fields have; a bag without a usable one is refused
with the choices."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer

from afforddex_core.perception.bags import TYPESTORE, BagError
from afforddex_core.perception.cloud_files import read_cloud
from afforddex_core.planner_benchmark import mug_cloud

T = TYPESTORE.types


def _cloud_msg(points: np.ndarray, dtype: str = "<f4"):
    datatype, size = (7, 4) if dtype.endswith("f4") else (8, 8)
    fields = [T["sensor_msgs/msg/PointField"](name=n, offset=i * size, datatype=datatype, count=1)
              for i, n in enumerate("xyz")]
    data = np.ascontiguousarray(points, dtype=dtype).view(np.uint8).reshape(-1)
    header = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=1, nanosec=0), frame_id="world")
    return T["sensor_msgs/msg/PointCloud2"](header=header, height=1, width=len(points), fields=fields,
                                            is_bigendian=False, point_step=3 * size, row_step=3 * size * len(points),
                                            data=data, is_dense=True)


def _bag(path, topics: dict[str, list]):
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        for t, (topic, msgs) in enumerate(topics.items()):
            conn = writer.add_connection(topic, msgs[0].__msgtype__, typestore=TYPESTORE)
            for i, msg in enumerate(msgs):
                writer.write(conn, (10 * t + i + 1) * 10**9, TYPESTORE.serialize_cdr(msg, msg.__msgtype__))
    return path


def test_the_last_scene_cloud_of_a_bag_is_read_in_either_float_type(tmp_path):
    first, last = mug_cloud(512, 0), mug_cloud(2048, 1)
    command = T["std_msgs/msg/String"](data="pick up the mug")
    bag = _bag(tmp_path / "bag", {"/afforddex/scene_cloud": [_cloud_msg(first), _cloud_msg(last, "<f8")],
                                  "/afforddex/command": [command], "/other_cloud": [_cloud_msg(first)]})
    np.testing.assert_allclose(read_cloud(bag), last, atol=1e-6)  # the scene cloud's topic first
    np.testing.assert_allclose(read_cloud(bag, "/other_cloud"), first, atol=1e-6)
    only = _bag(tmp_path / "only", {"/camera/points": [_cloud_msg(first)]})
    np.testing.assert_allclose(read_cloud(only), first, atol=1e-6)  # the bag's only cloud topic


@pytest.mark.parametrize("topics, topic, says", [
    ({"/afforddex/command": ["s"]}, None, "has no PointCloud2 topic"),
    ({"/a": ["c"], "/b": ["c"]}, None, "several PointCloud2 topics, ['/a', '/b']: name one"),
    ({"/a": ["c"]}, "/afforddex/command", "no PointCloud2 topic /afforddex/command"),
])
def test_a_bag_without_a_usable_cloud_is_refused_with_the_choices(tmp_path, topics, topic, says):
    made = {"s": T["std_msgs/msg/String"](data="x"), "c": _cloud_msg(mug_cloud(64, 0))}
    bag = _bag(tmp_path / "bag", {t: [made[k] for k in ks] for t, ks in topics.items()})
    with pytest.raises(BagError, match=says.replace("[", r"\[").replace("]", r"\]")):
        read_cloud(bag, topic)


def test_plan_takes_a_bag_and_its_cloud_topic(tmp_path):
    bag = _bag(tmp_path / "bag", {"/afforddex/scene_cloud": [_cloud_msg(mug_cloud(256, 0))]})
    done = subprocess.run([sys.executable, "-m", "afforddex_ros.cli", "plan", "--cloud", str(bag), "--cloud-topic",
                           "/camera/points", "--command", "lift the mug"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "no PointCloud2 topic /camera/points" in done.stderr, done.stderr
