"""The scene as the paper sees it: five virtual RGB-D cameras, fused into a 4096-point cloud with labels.

Labels come from the exact geometry: a point within 4 mm of the object takes the object's nearest part;
otherwise the shelf or the table, whichever is nearer."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import torch

from afforddex_core.data.objects.instance import ObjectInstance
from afforddex_core.data.objects.pieces import Piece, PiecesSdf
from afforddex_core.perception.camera import Intrinsics
from afforddex_core.perception.fusion import FusionConfig, fuse_frames
from afforddex_core.perception.placements import paper_five_views
from afforddex_core.perception.virtual_camera import RenderedView, ScenePart, VirtualScene

OBJECT, SHELF, TABLE = 0, 1, 2
ON_OBJECT = 0.004  # m
VIEWER_CAMERA = 2  # of the paper's five views, the one at -x looking along +x: the robot's side ("front")
CLOUD_INTRINSICS = Intrinsics(320, 240, 300.0, 300.0, 159.5, 119.5)
PART_COLOURS = [(0.85, 0.35, 0.25), (0.25, 0.55, 0.85), (0.95, 0.75, 0.2), (0.45, 0.75, 0.35), (0.7, 0.4, 0.8)]


@dataclass(frozen=True)
class LabelledCloud:
    points: np.ndarray  # (N, 3) float32, scene frame
    normals: np.ndarray  # (N, 3) float32
    object_label: np.ndarray  # (N,) int8: 0 object, 1 shelf, 2 table
    part_label: np.ndarray  # (N,) int8: the object's part index, -1 off the object
    viewer: RenderedView  # the full-resolution view from the robot's side


def scene_parts(obj: ObjectInstance, scene_from_object: np.ndarray, support: list[Piece]) -> list[ScenePart]:
    lm = obj.labelled_mesh
    parts = []
    for k in range(len(obj.parts)):
        sub = lm.mesh.submesh([np.flatnonzero(lm.face_part == k)], append=True)
        sub.apply_transform(scene_from_object)
        parts.append(ScenePart(sub, OBJECT, k, PART_COLOURS[k % len(PART_COLOURS)]))
    for p in support:
        kind = TABLE if p.part == "table" else SHELF
        colour = (0.55, 0.45, 0.35) if kind == TABLE else (0.6, 0.6, 0.62)
        parts.append(ScenePart(p.trimesh(), kind, -1, colour, checker=0.05 if kind == TABLE else 0.0))
    return parts


def label_points(points: np.ndarray, obj: ObjectInstance, scene_from_object: np.ndarray,
                 support: list[Piece]) -> tuple[np.ndarray, np.ndarray]:
    inv = np.linalg.inv(scene_from_object)
    local = torch.as_tensor(points @ inv[:3, :3].T + inv[:3, 3], dtype=torch.float32)
    d_obj = obj.sdf(local).numpy()
    per_part = np.stack([obj.sdf(local, part=p).numpy() for p in obj.parts], axis=1)
    table = [p for p in support if p.part == "table"]
    shelf = [p for p in support if p.part != "table"]
    pts = torch.as_tensor(points, dtype=torch.float32)
    d_table = PiecesSdf(table)(pts).numpy()
    d_shelf = PiecesSdf(shelf)(pts).numpy() if shelf else np.full(len(points), np.inf)
    on_object = np.abs(d_obj) < ON_OBJECT
    object_label = np.where(on_object, OBJECT, np.where(d_shelf < d_table, SHELF, TABLE)).astype(np.int8)
    part_label = np.where(on_object, per_part.argmin(axis=1), -1).astype(np.int8)
    return object_label, part_label


def render_scene(obj: ObjectInstance, scene_from_object: np.ndarray, support: list[Piece], seed: int,
                 noise_std: float = 0.0, fusion: FusionConfig = FusionConfig()) -> LabelledCloud:
    scene = VirtualScene(scene_parts(obj, scene_from_object, support))
    mesh = obj.labelled_mesh.mesh.copy().apply_transform(scene_from_object)
    lo, hi = mesh.bounds
    poses = paper_five_views(lo, hi)
    # the clouds from half-resolution views, all pixels: the same rays as the full views at pixel stride 2
    views = [scene.render(pose, CLOUD_INTRINSICS, noise_std=noise_std, seed=seed + k) for k, pose in enumerate(poses)]
    fusion = dataclasses.replace(fusion, pixel_stride=1)
    try:
        cloud = fuse_frames([v.frame for v in views], fusion)
    except ValueError:  # a small object gives too few 2 mm voxels: fuse finer
        cloud = fuse_frames([v.frame for v in views], dataclasses.replace(fusion, voxel=fusion.voxel / 2))
    object_label, part_label = label_points(cloud.points, obj, scene_from_object, support)
    viewer = scene.render(poses[VIEWER_CAMERA], seed=seed)  # full resolution, for the MLLM
    return LabelledCloud(cloud.points, cloud.normals, object_label, part_label, viewer)
