"""Render a point cloud (optionally coloured per point) and posed hand meshes to a PNG, headless (matplotlib Agg)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import trimesh  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

_LIGHT = np.array([0.4, -0.5, 0.75]) / np.linalg.norm([0.4, -0.5, 0.75])


def _shade(mesh: trimesh.Trimesh) -> np.ndarray:
    base = mesh.visual.face_colors[:, :3] / 255.0 if mesh.visual.kind == "face" else np.full((len(mesh.faces), 3), 0.6)
    lambert = 0.35 + 0.65 * np.abs(mesh.face_normals @ _LIGHT)
    return np.clip(base * lambert[:, None], 0, 1)


def render_scene(out: str | Path, points: np.ndarray | None = None, values: np.ndarray | None = None,
                 colors: np.ndarray | None = None, hands: Sequence[trimesh.Trimesh] = (), title: str = "",
                 elev: float = 25.0, azim: float = -60.0, size_px: int = 900, cmap: str = "inferno") -> Path:
    """Write a PNG. `values` (N,) in [0, 1] colour the points with `cmap` (affordance); `colors` (N, 3) directly."""
    fig = plt.figure(figsize=(size_px / 100, size_px / 100), dpi=100)
    ax = fig.add_subplot(projection="3d")
    extents = []
    if points is not None:
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 3:
            raise ValueError(f"points must be (N, 3), got {pts.shape}")
        if values is not None:
            c = plt.get_cmap(cmap)(np.clip(np.asarray(values, dtype=float), 0, 1))
        elif colors is not None:
            c = np.asarray(colors, dtype=float)
        else:
            c = np.tile([0.35, 0.55, 0.8], (len(pts), 1))
        ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], c=c, s=3, depthshade=False)
        extents.append(pts)
    for mesh in hands:
        tris = mesh.vertices[mesh.faces]
        ax.add_collection3d(Poly3DCollection(tris, facecolors=_shade(mesh), edgecolors="none", linewidths=0))
        extents.append(mesh.vertices)
    if extents:
        allp = np.concatenate(extents)
        centre, half = (allp.max(0) + allp.min(0)) / 2, (allp.max(0) - allp.min(0)).max() / 2 * 1.05
        for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=True):
            setter(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=elev, azim=azim)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    if title:
        ax.set_title(title)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, bbox_inches="tight")
    plt.close(fig)
    return out
