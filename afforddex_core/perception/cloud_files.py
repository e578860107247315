"""Reading scene clouds from files: .npy (N x 3), .npz (a `points` array), .ply / .pcd (open3d)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from afforddex_core import input_limits
from afforddex_core.input_limits import check_size


def read_cloud(path: str | Path) -> np.ndarray:
    """(N, 3) float32 points; raises ValueError with the reason for a file that holds no usable cloud."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no cloud file at {path}")
    check_size(path, input_limits.MAX_CLOUD_FILE_BYTES, "cloud file")
    suffix = path.suffix.lower()
    if suffix == ".npy":
        pts = np.load(path, allow_pickle=False)
    elif suffix == ".npz":
        with np.load(path, allow_pickle=False) as z:
            if "points" not in z.files:
                raise ValueError(f"{path} has no 'points' array (it has {z.files})")
            pts = z["points"]
    elif suffix in (".ply", ".pcd", ".xyz"):
        import open3d as o3d

        pts = np.asarray(o3d.io.read_point_cloud(str(path)).points)
    else:
        raise ValueError(f"{path}: unknown cloud format {suffix!r} (use .npy, .npz, .ply or .pcd)")
    pts = np.asarray(pts)
    if pts.ndim != 2 or pts.shape[1] < 3:
        raise ValueError(f"{path}: expected N x 3 points, got shape {pts.shape}")
    return pts[:, :3].astype(np.float32)
