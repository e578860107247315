"""Scenes for the support segmenter (affordance/support.py) beyond the dataset's own: what tells a shelf from
an object, shown on more pairs than the catalogue's.

In the dataset each category stands on one support (long tools on the cylindrical base, pens and toothbrushes in
the holder, headphones on the stand, the rest on the table), so a segmenter trained on it sees each shelf under a
few categories only, and a fold that holds out those categories never sees that shelf. Two kinds of scene fill
that in; neither has grasps or affordances, only the cloud and its labels:

- swapped: a release object on the other of table and base (a mug on the base, a knife on the table), settled
  by MuJoCo and rendered as a dataset scene is; objects of the holder and the stand keep theirs.
- shelf: a shelf alone on the table (base, holder or stand, its size drawn at random), every point support
  (`--shelves N`; none by default: in the trial of docs/models.md a bare pole taught the segmenter to gate pens).

A training run takes the swapped scenes of its own training objects only, and any shelf scenes.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import torch

from afforddex_core.data.objects.instance import ObjectInstance
from afforddex_core.data.objects.pieces import Piece, PiecesSdf
from afforddex_core.data.objects.supports import HOLDER_RADIUS, base_pieces, penholder_pieces, stand_pieces
from afforddex_core.data.scenes.cloud import CLOUD_INTRINSICS, SHELF, TABLE, render_scene
from afforddex_core.data.scenes.placement import place
from afforddex_core.perception.fusion import FusionConfig, fuse_frames
from afforddex_core.perception.placements import paper_five_views
from afforddex_core.perception.virtual_camera import ScenePart, VirtualScene

SWAPPED_SUPPORT = {"table": "base", "base": "table"}  # holder and stand objects keep their own
SHELVES = ("base", "penholder", "stand")


def swapped_scene(obj: ObjectInstance, seed: int) -> dict | None:
    """The object on the other of table and base, turned by its index's quarter turns; None for an object whose
    support has no swap. Raises UnstableObject when it does not stay on the new support."""
    other = SWAPPED_SUPPORT.get(obj.support)
    if other is None:
        return None
    moved = dataclasses.replace(obj, support=other)
    placement = place(moved, obj.index % 4)
    cloud = render_scene(moved, placement.scene_from_object, placement.support, seed)
    return _arrays(cloud.points, cloud.normals, cloud.object_label,
                   {"kind": "swapped", "object": obj.name, "category": obj.category, "support": other,
                    "own_support": obj.support})


def shelf_pieces(kind: str, rng: np.random.Generator) -> list[Piece]:
    """A shelf of `kind` with its free size drawn: the holder's hole, the stand's height; the base is fixed."""
    if kind == "base":
        return base_pieces(0.0, 0.0)
    if kind == "penholder":
        return penholder_pieces(float(rng.uniform(0.006, 0.6 * HOLDER_RADIUS)))
    if kind == "stand":
        return stand_pieces(float(rng.uniform(0.12, 0.2)))
    raise ValueError(f"unknown shelf {kind!r}; known: {', '.join(SHELVES)}")


def shelf_scene(kind: str, index: int, seed: int) -> dict:
    """A shelf alone on the table, seen by the dataset's five cameras framed on it; every point is support."""
    rng = np.random.default_rng([seed, index, SHELVES.index(kind)])
    pieces = shelf_pieces(kind, rng)
    table_top = max(p.matrix[2, 3] + p.size[2] for p in pieces if p.part == "table")
    lift = np.eye(4)
    lift[2, 3] = -table_top
    a = float(rng.uniform(0, 2 * np.pi))
    lift[:2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
    pieces = [p.moved(lift) for p in pieces]
    shelf = [p for p in pieces if p.part != "table"]
    meshes = [p.trimesh() for p in shelf]
    lo = np.min([m.bounds[0] for m in meshes], axis=0)
    hi = np.max([m.bounds[1] for m in meshes], axis=0)
    lo[2] = max(lo[2], 0.0)  # frame the shelf above the table
    scene = VirtualScene([ScenePart(m, SHELF, -1, (0.6, 0.6, 0.62)) for m in meshes]
                         + [ScenePart(p.trimesh(), TABLE, -1, (0.55, 0.45, 0.35), checker=0.05)
                            for p in pieces if p.part == "table"])
    views = [scene.render(pose, CLOUD_INTRINSICS, seed=seed + k) for k, pose in enumerate(paper_five_views(lo, hi))]
    fusion = dataclasses.replace(FusionConfig(), pixel_stride=1)
    try:
        cloud = fuse_frames([v.frame for v in views], fusion)
    except ValueError:  # a thin shelf gives too few 2 mm voxels: fuse finer
        cloud = fuse_frames([v.frame for v in views], dataclasses.replace(fusion, voxel=fusion.voxel / 2))
    pts = torch.as_tensor(cloud.points, dtype=torch.float32)
    d_shelf = PiecesSdf(shelf)(pts).numpy()
    d_table = PiecesSdf([p for p in pieces if p.part == "table"])(pts).numpy()
    label = np.where(d_shelf < d_table, SHELF, TABLE).astype(np.int8)
    return _arrays(cloud.points, cloud.normals, label, {"kind": "shelf", "object": None, "category": None,
                                                        "support": kind})


def _arrays(points: np.ndarray, normals: np.ndarray, object_label: np.ndarray, meta: dict) -> dict:
    return {"points": points.astype(np.float32), "normals": normals.astype(np.float32),
            "object_label": object_label.astype(np.int8), "meta": json.dumps(meta)}
