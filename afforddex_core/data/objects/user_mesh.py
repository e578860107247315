"""Users' own objects: a mesh with a part label per face.

Format: a mesh file trimesh reads (OBJ, PLY, STL, ...; metres, any pose: it is moved to rest on z = 0,
centred in x and y) and a JSON file beside it:

    {"category": "mug", "parts": ["handle", "body"], "face_parts": [1, 1, 0, ...],   # one per face
     "support": "table"}                                                            # optional

The mesh must be watertight and every face labelled with a listed part; a category of the semantic
table must use its part names. A new category also says which parts each intention is meaningful for
(what semantics.yaml says of the known ones), so that its grasps get their intentions:

    {"category": "brick", "parts": ["body"], "face_parts": [0, ...],
     "intentions": {"use": [], "hold": ["body"], "lift": ["body"], "handover": ["body"]}}

The object's signed distance is sampled on a grid from the exact mesh (open3d) and interpolated
differentiably; MuJoCo collides with the convex hull of each part.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import open3d as o3d
import torch
import trimesh

from afforddex_core import input_limits
from afforddex_core.data.objects.instance import LabelledMesh, ObjectError, ObjectInstance
from afforddex_core.data.objects.supports import SUPPORTS
from afforddex_core.data.semantics import INTENTIONS, CategorySemantics, category_semantics, semantic_table
from afforddex_core.hand.object_sdf import SdfGrid
from afforddex_core.input_limits import check_size

GRID = 64  # cells per side of the sdf grids
MARGIN = 0.03  # m around the object


def _grid_points(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, float]:
    voxel = float(np.max(hi - lo) / (GRID - 1))
    axes = [lo[i] + voxel * np.arange(GRID) for i in range(3)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3), voxel


def _scene(mesh: trimesh.Trimesh) -> o3d.t.geometry.RaycastingScene:
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(np.asarray(mesh.vertices, np.float32)),
                        o3d.core.Tensor(np.asarray(mesh.faces, np.uint32)))
    return scene


@dataclass(frozen=True)
class MeshObject(ObjectInstance):
    mesh: trimesh.Trimesh | None = field(default=None, compare=False)
    face_part: np.ndarray | None = field(default=None, compare=False)
    source: str = ""
    semantics: CategorySemantics | None = field(default=None, compare=False)  # a new category's, from its JSON

    @property
    def name(self) -> str:
        return f"user_{Path(self.source).stem}"

    @cached_property
    def labelled_mesh(self) -> LabelledMesh:
        return LabelledMesh(self.mesh, self.face_part)

    @cached_property
    def _grids(self) -> dict[str | None, SdfGrid]:
        lo, hi = self.mesh.bounds[0] - MARGIN, self.mesh.bounds[1] + MARGIN
        pts, voxel = _grid_points(lo, hi)
        q = o3d.core.Tensor(pts.astype(np.float32))
        grids = {None: np.asarray(_scene(self.mesh).compute_signed_distance(q).numpy())}
        for k, part in enumerate(self.parts):  # unsigned distance to each part's faces
            sub = self.mesh.submesh([np.flatnonzero(self.face_part == k)], append=True)
            grids[part] = np.asarray(_scene(sub).compute_distance(q).numpy())
        return {key: SdfGrid(torch.tensor(v.reshape(GRID, GRID, GRID)), torch.tensor(lo, dtype=torch.float32), voxel)
                for key, v in grids.items()}

    def sdf(self, points: torch.Tensor, part: str | None = None) -> torch.Tensor:
        if part is not None and part not in self.parts:
            raise ObjectError(f"{self.name} has no part {part!r} (parts: {', '.join(self.parts)})")
        return self._grids[part].query(points).to(points.dtype)

    def part_hulls(self) -> list[tuple[str, trimesh.Trimesh]]:
        return [(p, self.mesh.submesh([np.flatnonzero(self.face_part == k)], append=True).convex_hull)
                for k, p in enumerate(self.parts)]

    def to_record(self) -> dict:
        return {**super().to_record(), "mesh": self.source}


def load_user_object(mesh_path: Path, labels_path: Path | None = None, index: int = 0) -> MeshObject:
    """Read, check and normalise a labelled user mesh; errors say what is wrong and how to fix it."""
    mesh_path = Path(mesh_path)
    labels_path = Path(labels_path) if labels_path else mesh_path.with_suffix(".json")
    for p in (mesh_path, labels_path):
        if not p.is_file():
            raise ObjectError(f"{p} does not exist")
    try:
        check_size(mesh_path, input_limits.MAX_MESH_BYTES, "mesh")
        check_size(labels_path, input_limits.MAX_MESH_BYTES, "label file")
        mesh = trimesh.load(mesh_path, force="mesh", process=False)  # keep the face order the labels follow
        labels = json.loads(labels_path.read_text())
    except (ValueError, OSError) as exc:
        raise ObjectError(f"cannot read {mesh_path.name} / {labels_path.name}: {exc}") from exc
    if len(mesh.faces) > input_limits.MAX_MESH_FACES:
        raise ObjectError(f"{mesh_path.name} has {len(mesh.faces)} faces; at most {input_limits.MAX_MESH_FACES} "
                          "are accepted (decimate it first)")
    name = mesh_path.stem
    parts, face_part = labels.get("parts"), np.asarray(labels.get("face_parts", []))
    category, support = labels.get("category"), labels.get("support", "table")
    if not category or not parts:
        raise ObjectError(f"{labels_path.name}: needs 'category' and a non-empty 'parts' list")
    if support not in SUPPORTS:
        raise ObjectError(f"{labels_path.name}: support {support!r} is not one of {', '.join(SUPPORTS)}")
    if len(face_part) != len(mesh.faces):
        raise ObjectError(f"{name}: {len(mesh.faces)} faces but {len(face_part)} labels in 'face_parts'")
    unlabelled = int(((face_part < 0) | (face_part >= len(parts))).sum())
    if unlabelled:
        raise ObjectError(f"{name}: {unlabelled} faces have no part (labels must index 'parts', 0..{len(parts) - 1})")
    if not mesh.is_watertight:
        raise ObjectError(f"{name}: the mesh is not watertight ({len(mesh.faces)} faces; close its holes, "
                          "e.g. with trimesh.repair.fill_holes or a remesher, and keep the labels per face)")
    known = semantic_table().get(category)
    if known is not None and set(parts) - set(known.parts):
        raise ObjectError(f"{name}: category {category} has parts {list(known.parts)}; "
                          f"{sorted(set(parts) - set(known.parts))} are not among them")
    semantics = None  # a known category's come from the table
    if known is not None and "intentions" in labels:
        raise ObjectError(f"{labels_path.name}: {category} is a known category, whose intentions come from the "
                          "semantic table; leave 'intentions' out")
    if known is None:
        if "intentions" not in labels:
            raise ObjectError(f"{labels_path.name}: {category!r} is a new category, so say which parts each intention "
                              f"is meaningful for, e.g. \"intentions\": {{\"use\": [\"{parts[0]}\"], \"hold\": "
                              f"[\"{parts[0]}\"], \"lift\": [\"{parts[0]}\"], \"handover\": [\"{parts[0]}\"]}} "
                              f"(intentions: {', '.join(INTENTIONS)}; an empty list where none is)")
        try:
            semantics = category_semantics(category, tuple(parts), labels["intentions"], labels_path.name)
        except ValueError as exc:
            raise ObjectError(str(exc)) from exc
    extent = mesh.extents.max()
    if not 0.01 <= extent <= 1.0:
        raise ObjectError(f"{name}: {extent:.3g} across; meshes are read in metres (scale it)")
    shift = np.eye(4)
    lo, hi = mesh.bounds
    shift[:3, 3] = (-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2])
    mesh = mesh.copy()
    mesh.apply_transform(shift)
    return MeshObject(category, index, {}, (), tuple(parts), support, mesh=mesh, face_part=face_part.astype(int),
                      source=str(mesh_path), semantics=semantics)
