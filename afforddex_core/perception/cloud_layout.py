"""Columns of a PointCloud2-shaped message (a ROS message or a rosbags one: both carry `fields` with name, offset,
datatype and count, and height, width, point_step, row_step, is_bigendian, data), without ROS: the nodes read the
clouds they are sent with it, and `read_cloud` the clouds of a recorded bag."""

from __future__ import annotations

from typing import Any

import numpy as np

FLOAT32, FLOAT64 = 7, 8  # sensor_msgs/PointField datatypes
# The field types a cloud's columns are read from, with their numpy type and size in bytes.
_READABLE = {FLOAT32: ("f4", 4), FLOAT64: ("f8", 8)}


def cloud_columns(msg: Any, names: list[str]) -> np.ndarray:
    """(N, len(names)) float32 columns of the named FLOAT32 or FLOAT64 fields; raises ValueError on a bad layout.
    Float32 columns keep their bits (a packed `rgb` survives)."""
    by_name = {f.name: f for f in msg.fields}
    missing = [n for n in names if n not in by_name]
    if missing:
        raise ValueError(f"point cloud lacks fields {missing}; it has {sorted(by_name)}")
    bad = [n for n in names if by_name[n].datatype not in _READABLE or by_name[n].count != 1]
    if bad:
        raise ValueError(f"fields {bad} are not single float32 or float64 values")
    n = msg.width * msg.height
    data = bytes(msg.data)
    if msg.point_step <= 0 or len(data) < n * msg.point_step or msg.row_step < msg.width * msg.point_step:
        raise ValueError(f"point cloud data ({len(data)} bytes) does not fit {n} points of {msg.point_step} bytes")
    if any(by_name[nm].offset + _READABLE[by_name[nm].datatype][1] > msg.point_step for nm in names):
        raise ValueError("a field offset lies outside point_step")
    if msg.height > 1 and len(data) < msg.row_step * msg.height:
        raise ValueError(f"point cloud data ({len(data)} bytes) does not fit {msg.height} rows of {msg.row_step} bytes")
    raw = np.frombuffer(data, dtype=np.uint8)
    rows = raw[: msg.row_step * msg.height].reshape(msg.height, msg.row_step) if msg.height > 1 else raw[None, :]
    pts = rows[:, : msg.width * msg.point_step].reshape(n, msg.point_step)
    order = ">" if msg.is_bigendian else "<"
    columns = []
    for nm in names:
        code, size = _READABLE[by_name[nm].datatype]
        off = by_name[nm].offset
        columns.append(pts[:, off: off + size].copy().view(order + code)[:, 0].astype(np.float32))
    return np.stack(columns, axis=1) if columns else np.zeros((n, 0), np.float32)
