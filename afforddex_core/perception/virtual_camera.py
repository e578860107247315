"""Virtual RGB-D cameras: depth, shaded RGB and per-pixel object/part ids by open3d raycasting."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d
import trimesh

from afforddex_core.perception.camera import CameraFrame, Intrinsics

_LIGHT = np.array([0.3, -0.4, 0.87]) / np.linalg.norm([0.3, -0.4, 0.87])


@dataclass(frozen=True)
class ScenePart:
    """A mesh in the world frame, with its object id, part id and colour (RGB 0..1)."""

    mesh: trimesh.Trimesh
    object_id: int
    part_id: int
    color: tuple[float, float, float]
    checker: float = 0.0  # > 0: a checkerboard texture of this cell size (m), e.g. for the table


@dataclass(frozen=True)
class RenderedView:
    frame: CameraFrame
    object_ids: np.ndarray  # (H, W) int32, -1 = background
    part_ids: np.ndarray  # (H, W) int32, -1 = background


class VirtualScene:
    def __init__(self, parts: list[ScenePart]) -> None:
        if not parts:
            raise ValueError("a virtual scene needs at least one mesh")
        self.parts = parts
        self.scene = o3d.t.geometry.RaycastingScene()
        for p in parts:
            m = o3d.t.geometry.TriangleMesh()
            m.vertex.positions = o3d.core.Tensor(np.asarray(p.mesh.vertices, dtype=np.float32))
            m.triangle.indices = o3d.core.Tensor(np.asarray(p.mesh.faces, dtype=np.int32))
            self.scene.add_triangles(m)

    def render(self, pose: np.ndarray, intrinsics: Intrinsics = Intrinsics.default(), noise_std: float = 0.0,
               seed: int = 0, stamp: float = 0.0, frame_id: str = "camera") -> RenderedView:
        """Depth (m, 0 = no hit), RGB and ids seen by an optical camera at world_from_camera `pose`.

        noise_std > 0 adds depth noise growing with range, sigma = noise_std * z^2 (structured-light-like).
        """
        k = intrinsics
        extrinsic = np.linalg.inv(np.asarray(pose, dtype=float))
        rays = o3d.t.geometry.RaycastingScene.create_rays_pinhole(
            o3d.core.Tensor(k.matrix), o3d.core.Tensor(extrinsic), k.width, k.height)
        hit = self.scene.cast_rays(rays)
        t = hit["t_hit"].numpy()
        r = rays.numpy()
        points = r[..., :3] + r[..., 3:] * np.where(np.isfinite(t), t, 0.0)[..., None]
        ok = np.isfinite(t)
        depth = np.zeros((k.height, k.width), dtype=np.float32)
        cam = points[ok] @ extrinsic[:3, :3].T + extrinsic[:3, 3]
        depth[ok] = cam[:, 2]
        if noise_std > 0:
            rng = np.random.default_rng(seed)
            depth[ok] += rng.normal(0.0, 1.0, ok.sum()).astype(np.float32) * noise_std * depth[ok] ** 2
        geom = hit["geometry_ids"].numpy().astype(np.int64)
        object_ids = np.full(depth.shape, -1, np.int32)
        part_ids = np.full(depth.shape, -1, np.int32)
        rgb = np.full((k.height, k.width, 3), 235, np.uint8)  # light background
        normals = hit["primitive_normals"].numpy()
        for gi, part in enumerate(self.parts):
            m = ok & (geom == gi)
            if not m.any():
                continue
            object_ids[m], part_ids[m] = part.object_id, part.part_id
            color = np.tile(np.asarray(part.color), (int(m.sum()), 1))
            if part.checker > 0:
                cell = np.floor(points[m][:, :2] / part.checker).astype(int).sum(1) % 2
                color = color * (0.75 + 0.25 * cell[:, None])
            shade = 0.35 + 0.65 * np.abs(normals[m] @ _LIGHT)
            rgb[m] = np.clip(color * shade[:, None] * 255, 0, 255).astype(np.uint8)
        frame = CameraFrame(depth, k, np.asarray(pose, dtype=float), rgb, stamp, frame_id)
        return RenderedView(frame, object_ids, part_ids)
