"""sensor_msgs/PointCloud2 <-> numpy: written as float32 fields (x, y, z, normals, affordance, ...); read from
float32 or float64 fields, as drivers and users' own nodes publish either."""

from __future__ import annotations

import numpy as np
from sensor_msgs.msg import PointCloud2, PointField

from afforddex_core.perception.cloud_layout import cloud_columns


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


def from_pointcloud2(msg: PointCloud2, names: list[str]) -> np.ndarray:
    """(N, len(names)) float32 columns of the named FLOAT32 or FLOAT64 fields; raises ValueError on a bad layout."""
    return cloud_columns(msg, names)
