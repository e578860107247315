"""PointCloud2 <-> numpy: the layouts drivers and users' nodes publish are read; bad layouts are refused clearly."""

from __future__ import annotations

import numpy as np
import pytest
from sensor_msgs.msg import PointCloud2, PointField

from afforddex_ros.pointcloud import from_pointcloud2, to_pointcloud2

XYZ = np.array([[0.1, -0.2, 0.3], [1.5, 2.25, -3.0], [0.0, 0.5, 1e-3]])


def _cloud(dtype: str, datatype: int, *, pad: int = 0, big: bool = False, height: int = 1) -> PointCloud2:
    """x y z of XYZ (repeated per row) in `dtype`, each point followed by `pad` spare bytes."""
    size = np.dtype(dtype).itemsize
    step = 3 * size + pad
    order = ">" if big else "<"
    rows = np.zeros((height * len(XYZ), step), np.uint8)
    rows[:, : 3 * size] = np.tile(XYZ, (height, 1)).astype(order + dtype).view(np.uint8).reshape(-1, 3 * size)
    msg = PointCloud2(height=height, width=len(XYZ), is_bigendian=big, point_step=step, row_step=step * len(XYZ))
    msg.fields = [PointField(name=n, offset=i * size, datatype=datatype, count=1) for i, n in enumerate("xyz")]
    msg.data = rows.tobytes()
    return msg


@pytest.mark.parametrize("dtype, datatype", [("f4", PointField.FLOAT32), ("f8", PointField.FLOAT64)])
@pytest.mark.parametrize("big", [False, True])
def test_float32_and_float64_clouds_of_either_byte_order_read_alike(dtype, datatype, big):
    got = from_pointcloud2(_cloud(dtype, datatype, pad=4, big=big), ["x", "y", "z"])
    assert got.dtype == np.float32 and got.shape == (3, 3)
    np.testing.assert_allclose(got, XYZ, rtol=1e-6)


def test_an_organised_cloud_reads_row_by_row():
    got = from_pointcloud2(_cloud("f8", PointField.FLOAT64, height=2), ["z", "x"])
    np.testing.assert_allclose(got, np.tile(XYZ[:, [2, 0]], (2, 1)), rtol=1e-6)


def test_what_is_written_reads_back_bit_for_bit():
    rgb = np.array([0x00FF8000, 0x000000FF, 0x00123456], np.uint32).view(np.float32)
    msg = to_pointcloud2({"xyz": XYZ, "rgb": rgb}, "world")
    back = from_pointcloud2(msg, ["x", "y", "z", "rgb"])
    np.testing.assert_array_equal(back[:, :3], XYZ.astype(np.float32))
    np.testing.assert_array_equal(back[:, 3].view(np.uint32), rgb.view(np.uint32))


def _spoil(msg: PointCloud2, what: str) -> PointCloud2:
    if what == "missing":
        msg.fields = msg.fields[:2]
    elif what == "integer":
        msg.fields[2].datatype = PointField.INT32
    elif what == "short":
        msg.data = bytes(msg.data)[:-1]
    elif what == "offset":
        msg.fields[2].offset = msg.point_step - 2
    elif what == "rows":  # two padded rows, the last one cut short: enough bytes for the points, not the rows
        msg.height, msg.row_step = 2, msg.row_step + 8
        msg.data = bytes(msg.row_step * 2 - 4)
    return msg


@pytest.mark.parametrize("what, says", [("missing", "lacks fields ['z']"), ("integer", "not single float32 or float64"),
                                        ("short", "does not fit 3 points"), ("offset", "offset lies outside"),
                                        ("rows", "does not fit 2 rows")])
def test_a_bad_layout_is_refused_with_what_is_wrong(what, says):
    with pytest.raises(ValueError, match=says.replace("[", r"\[").replace("]", r"\]")):
        from_pointcloud2(_spoil(_cloud("f8", PointField.FLOAT64), what), ["x", "y", "z"])
