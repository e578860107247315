"""sensor_msgs/PointCloud2 <-> numpy: written as float32 fields (x, y, z, normals, affordance, ...); read from
float32 or float64 fields, as drivers and users' own nodes publish either."""

from __future__ import annotations

import numpy as np
from sensor_msgs.msg import PointCloud2, PointField


def to_pointcloud2(fields: dict[str, np.ndarray], frame_id: str, stamp=None) -> PointCloud2:
    """A dense, unorganised cloud; `fields` maps names to (N,) or (N, k) arrays (k columns -> name_0..)."""
    columns: list[tuple[str, np.ndarray]] = []
    for name, values in fields.items():
        v = np.asarray(values, dtype=np.float32)
        if v.ndim == 1:
            columns.append((name, v))
        else:
            columns += [(n, v[:, i]) for i, n in enumerate(_names(name, v.shape[1]))]
    n = len(columns[0][1])
    if any(len(c) != n for _, c in columns):
        raise ValueError("all point fields need the same number of points")
    data = np.stack([c for _, c in columns], axis=1).astype("<f4")
    msg = PointCloud2(height=1, width=n, is_bigendian=False, point_step=4 * len(columns), row_step=4 * len(columns) * n,
                      is_dense=True)
    msg.fields = [PointField(name=name, offset=4 * i, datatype=PointField.FLOAT32, count=1)
                  for i, (name, _) in enumerate(columns)]
    msg.header.frame_id = frame_id
    if stamp is not None:
        msg.header.stamp = stamp
    msg.data = data.tobytes()
    return msg


def _names(name: str, k: int) -> list[str]:
    if name == "xyz" and k == 3:
        return ["x", "y", "z"]
    if name == "normal" and k == 3:
        return ["normal_x", "normal_y", "normal_z"]
    return [f"{name}_{i}" for i in range(k)]


# The field types a cloud's columns are read from, with their numpy type and size in bytes.
_READABLE = {PointField.FLOAT32: ("f4", 4), PointField.FLOAT64: ("f8", 8)}


def from_pointcloud2(msg: PointCloud2, names: list[str]) -> np.ndarray:
    """(N, len(names)) float32 columns of the named FLOAT32 or FLOAT64 fields; raises ValueError on a bad
    layout. Float32 columns keep their bits (a packed `rgb` survives)."""
    by_name = {f.name: f for f in msg.fields}
    missing = [n for n in names if n not in by_name]
    if missing:
        raise ValueError(f"point cloud lacks fields {missing}; it has {sorted(by_name)}")
    bad = [n for n in names if by_name[n].datatype not in _READABLE or by_name[n].count != 1]
    if bad:
        raise ValueError(f"fields {bad} are not single float32 or float64 values")
    n = msg.width * msg.height
    if msg.point_step <= 0 or len(msg.data) < n * msg.point_step or msg.row_step < msg.width * msg.point_step:
        raise ValueError(f"point cloud data ({len(msg.data)} bytes) does not fit {n} points of {msg.point_step} bytes")
    if any(by_name[nm].offset + _READABLE[by_name[nm].datatype][1] > msg.point_step for nm in names):
        raise ValueError("a field offset lies outside point_step")
    if msg.height > 1 and len(msg.data) < msg.row_step * msg.height:
        raise ValueError(f"point cloud data ({len(msg.data)} bytes) does not fit {msg.height} rows of {msg.row_step} bytes")
    raw = np.frombuffer(bytes(msg.data), dtype=np.uint8)
    rows = raw[: msg.row_step * msg.height].reshape(msg.height, msg.row_step) if msg.height > 1 else raw[None, :]
    pts = rows[:, : msg.width * msg.point_step].reshape(n, msg.point_step)
    order = ">" if msg.is_bigendian else "<"
    columns = []
    for nm in names:
        code, size = _READABLE[by_name[nm].datatype]
        off = by_name[nm].offset
        columns.append(pts[:, off: off + size].copy().view(order + code)[:, 0].astype(np.float32))
    return np.stack(columns, axis=1) if columns else np.zeros((n, 0), np.float32)
