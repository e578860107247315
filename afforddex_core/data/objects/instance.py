"""One generated object: its category, shape parameters and part-labelled pieces."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import torch
import trimesh

from afforddex_core.data.objects.pieces import Piece, PiecesSdf, pieces_sdf

DENSITY = 500.0  # kg/m^3: daily objects are hollow or light; gives 50-400 g for these sizes
MASS_RANGE = (0.03, 0.4)


class ObjectError(ValueError):
    """An object that cannot be used: the message says why."""


@dataclass(frozen=True)
class LabelledMesh:
    mesh: trimesh.Trimesh
    face_part: np.ndarray  # (F,) index into ObjectInstance.parts


@dataclass(frozen=True)
class ObjectInstance:
    """An object in its resting frame: z up, its lowest point on z = 0, centred in x and y."""

    category: str
    index: int
    params: dict[str, float]
    pieces: tuple[Piece, ...]
    parts: tuple[str, ...]
    support: str = "table"  # what it stands on in a scene: table | base | penholder | stand
    meta: dict = field(default_factory=dict, compare=False)

    @property
    def name(self) -> str:
        return f"{self.category}_{self.index:03d}"

    def part_pieces(self, part: str) -> list[Piece]:
        out = [p for p in self.pieces if p.part == part]
        if not out:
            raise ObjectError(f"{self.name} has no part {part!r} (parts: {', '.join(self.parts)})")
        return out

    # ----- geometry -----
    def sdf(self, points: torch.Tensor, part: str | None = None) -> torch.Tensor:
        """Signed distance to the object (or to one part's pieces); differentiable in the points."""
        if part not in self._sdfs:
            self._sdfs[part] = PiecesSdf(list(self.pieces) if part is None else self.part_pieces(part))
        return self._sdfs[part](points)

    @cached_property
    def _sdfs(self) -> dict[str | None, PiecesSdf]:
        return {}

    @cached_property
    def labelled_mesh(self) -> LabelledMesh:
        """The watertight union of the pieces; each face labelled with the part whose piece it lies on."""
        meshes = [p.trimesh() for p in self.pieces]
        union = meshes[0] if len(meshes) == 1 else trimesh.boolean.union(meshes, engine="manifold")
        if not union.is_watertight:
            raise ObjectError(f"{self.name}: the union of its pieces is not watertight")
        centres = torch.tensor(np.array(union.triangles_center), dtype=torch.float64)
        dist = torch.stack([pieces_sdf([p], centres).abs() for p in self.pieces], dim=1)  # (F, pieces)
        piece_part = torch.tensor([self.parts.index(p.part) for p in self.pieces])
        return LabelledMesh(union, piece_part[dist.argmin(dim=1)].numpy())

    def surface(self, count: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(points, outward normals, part index) sampled evenly on the mesh surface."""
        lm = self.labelled_mesh
        pts, faces = trimesh.sample.sample_surface_even(lm.mesh, count, seed=seed)
        if len(pts) < count:  # even sampling can fall short; top up uniformly
            more, more_faces = trimesh.sample.sample_surface(lm.mesh, count - len(pts), seed=seed + 1)
            pts, faces = np.concatenate([pts, more]), np.concatenate([faces, more_faces])
        return np.asarray(pts), lm.mesh.face_normals[faces], lm.face_part[faces]

    @cached_property
    def bounds(self) -> np.ndarray:
        return self.labelled_mesh.mesh.bounds

    @property
    def mass(self) -> float:
        return float(np.clip(self.labelled_mesh.mesh.volume * DENSITY, *MASS_RANGE))

    # ----- storage -----
    def to_record(self) -> dict:
        return {"name": self.name, "category": self.category, "index": self.index, "support": self.support,
                "params": {k: round(float(v), 6) for k, v in self.params.items()}}
