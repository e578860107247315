"""Reading scene clouds from files: .npy (N x 3), .npz (a `points` array), .ply / .pcd (open3d), or a rosbag2 bag
folder (its last PointCloud2: `bag_clouds`)."""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np

from afforddex_core import input_limits
from afforddex_core.input_limits import check_size


def read_cloud(path: str | Path, topic: str | None = None) -> np.ndarray:
    """(N, 3) float32 points; raises ValueError with the reason for a file that holds no usable cloud. A folder is
    read as a rosbag2 bag: the last cloud on `topic` (default: the scene cloud's, or the bag's only cloud topic)."""
    path = Path(path)
    if path.is_dir():
        from afforddex_core.perception.bag_clouds import last_bag_cloud

        return last_bag_cloud(path, topic)
    if topic is not None:
        raise ValueError(f"{path}: a cloud topic is given, but this is not a bag folder")
    if not path.is_file():
        raise FileNotFoundError(f"no cloud file at {path}")
    check_size(path, input_limits.MAX_CLOUD_FILE_BYTES, "cloud file")
    suffix = path.suffix.lower()
    if suffix in (".npy", ".npz"):
        pts = _numpy_points(path, suffix)
    elif suffix in (".ply", ".pcd", ".xyz"):
        import open3d as o3d

        pts = np.asarray(o3d.io.read_point_cloud(str(path)).points)
        if not len(pts):
            raise ValueError(f"{path}: open3d read no points from it (an empty cloud, or not a {suffix} point cloud)")
    else:
        hint = " (for a bag, give its folder)" if suffix in (".mcap", ".db3", ".yaml") else ""
        raise ValueError(f"{path}: unknown cloud format {suffix!r} (use .npy, .npz, .ply, .pcd or a bag folder){hint}")
    pts = np.asarray(pts)
    if pts.ndim != 2 or pts.shape[1] < 3:
        raise ValueError(f"{path}: expected N x 3 points, got shape {pts.shape}")
    if not np.issubdtype(pts.dtype, np.number) or np.issubdtype(pts.dtype, np.complexfloating):
        raise ValueError(f"{path}: the points must be real numbers, got dtype {pts.dtype}")
    return pts[:, :3].astype(np.float32)


def _numpy_points(path: Path, suffix: str) -> np.ndarray:
    """The array of a .npy file, or the `points` array of a .npz; never unpickles."""
    try:
        if suffix == ".npy":
            return np.load(path, allow_pickle=False)
        with np.load(path, allow_pickle=False) as z:
            names = z.files
            points = z["points"] if "points" in names else None
    except (OSError, EOFError, ValueError, zipfile.BadZipFile) as e:  # numpy's errors for what is no array file
        raise ValueError(f"{path}: not a readable NumPy {suffix} file ({e})") from e
    if points is None:
        raise ValueError(f"{path} has no 'points' array (it has {names})")
    return points
