"""Convex primitive pieces: the building blocks of the parametric objects.

A piece is a box (half extents), a cylinder or capsule (radius, half length along its
local z) or a sphere (radius), placed by a 4x4 pose in the object frame and labelled with
the part it belongs to. The union of an object's pieces is the object: its signed
distance is the minimum over pieces (exact outside, a bound inside), MuJoCo collides the
pieces as geoms, and the watertight mesh is their boolean union.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
import trimesh

from afforddex_core.hand.primitive_sdf import primitive_sdf

SIZES = {"box": 3, "cylinder": 2, "capsule": 2, "sphere": 1}


@dataclass(frozen=True)
class Piece:
    kind: str
    size: tuple[float, ...]
    pose: tuple[tuple[float, ...], ...]  # 4x4 object_from_piece, rows
    part: str

    def __post_init__(self) -> None:
        if self.kind not in SIZES or len(self.size) != SIZES[self.kind] or min(self.size) <= 0:
            raise ValueError(f"piece {self.kind!r} of part {self.part!r} needs {SIZES.get(self.kind, '?')} "
                             f"positive sizes, got {self.size}")

    @property
    def matrix(self) -> np.ndarray:
        return np.asarray(self.pose, dtype=float)

    def moved(self, transform: np.ndarray) -> Piece:
        return Piece(self.kind, self.size, _rows(transform @ self.matrix), self.part)

    def trimesh(self, sections: int = 32) -> trimesh.Trimesh:
        k, s = self.kind, self.size
        if k == "box":
            m = trimesh.creation.box(extents=2 * np.asarray(s))
        elif k == "cylinder":
            m = trimesh.creation.cylinder(radius=s[0], height=2 * s[1], sections=sections)
        elif k == "capsule":
            # built at unit radius and scaled: trimesh merges the close vertices of a tiny capsule
            m = trimesh.creation.capsule(radius=1.0, height=2 * s[1] / s[0], count=[sections // 2, sections // 4])
            m.apply_scale(s[0])
        else:
            m = trimesh.creation.icosphere(subdivisions=3, radius=s[0])
        m.apply_transform(self.matrix)
        return m

    def volume(self) -> float:
        k, s = self.kind, self.size
        if k == "box":
            return 8 * s[0] * s[1] * s[2]
        if k == "cylinder":
            return np.pi * s[0] ** 2 * 2 * s[1]
        if k == "capsule":
            return np.pi * s[0] ** 2 * 2 * s[1] + 4 / 3 * np.pi * s[0] ** 3
        return 4 / 3 * np.pi * s[0] ** 3


def _rows(m: np.ndarray) -> tuple[tuple[float, ...], ...]:
    return tuple(tuple(float(v) for v in row) for row in np.asarray(m))


def _frame_along(axis: np.ndarray) -> np.ndarray:
    """A rotation whose z column is `axis` (unit)."""
    z = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def posed(rotation: np.ndarray, centre) -> tuple[tuple[float, ...], ...]:
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = rotation, centre
    return _rows(m)


def box(part: str, centre, half, yaw: float = 0.0, pitch: float = 0.0) -> Piece:
    cy, sy, cp, sp = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    return Piece("box", tuple(float(h) for h in half), posed(rz @ ry, centre), part)


def _between(kind: str, part: str, p0, p1, radius: float) -> Piece:
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    axis = p1 - p0
    length = float(np.linalg.norm(axis))
    if length < 1e-9:
        raise ValueError(f"{kind} of part {part!r} has zero length")
    return Piece(kind, (float(radius), length / 2), posed(_frame_along(axis), (p0 + p1) / 2), part)


def cylinder(part: str, p0, p1, radius: float) -> Piece:
    """A cylinder whose axis runs from p0 to p1."""
    return _between("cylinder", part, p0, p1, radius)


def capsule(part: str, p0, p1, radius: float) -> Piece:
    """A capsule whose segment runs from p0 to p1 (the caps reach `radius` beyond them)."""
    return _between("capsule", part, p0, p1, radius)


def sphere(part: str, centre, radius: float) -> Piece:
    return Piece("sphere", (float(radius),), posed(np.eye(3), centre), part)


def arc(part: str, centre, radius: float, tube: float, start: float, stop: float, segments: int,
        plane: str = "xz") -> list[Piece]:
    """Capsules along a circular arc (angles in rad) in the plane through `centre` spanned by `plane`."""
    a, b = ("xyz".index(plane[0]), "xyz".index(plane[1]))
    pts = []
    for t in np.linspace(start, stop, segments + 1):
        p = np.array(centre, float)
        p[a] += radius * np.cos(t)
        p[b] += radius * np.sin(t)
        pts.append(p)
    return [capsule(part, pts[i], pts[i + 1], tube) for i in range(segments)]


class PiecesSdf:
    """The union's signed distance, vectorised over the pieces of each kind (build once, query often)."""

    def __init__(self, pieces: list[Piece], dtype: torch.dtype = torch.float32) -> None:
        if not pieces:
            raise ValueError("no pieces")
        self.dtype = dtype
        self.groups = []
        for kind in sorted({p.kind for p in pieces}):
            mine = [p for p in pieces if p.kind == kind]
            inv = torch.tensor(np.stack([np.linalg.inv(p.matrix) for p in mine]), dtype=dtype)
            size = torch.tensor([p.size for p in mine], dtype=dtype)  # (P, s)
            self.groups.append((kind, inv, size))

    def __call__(self, points: torch.Tensor) -> torch.Tensor:
        flat = points.reshape(-1, 3)
        out = None
        for kind, inv, size in self.groups:
            inv, size = inv.to(flat.dtype), size.to(flat.dtype)
            local = torch.einsum("pij,nj->pni", inv[:, :3, :3], flat) + inv[:, None, :3, 3]  # (P, N, 3)
            # boxes broadcast half extents (P, 1, 3); round kinds index size[0], size[1] as (P, 1) each
            args = size[:, None, :] if kind == "box" else size.T[..., None]
            d = primitive_sdf(kind, local, args)
            d = d.min(dim=0).values
            out = d if out is None else torch.minimum(out, d)
        return out.reshape(points.shape[:-1])


def pieces_sdf(pieces: list[Piece], points: torch.Tensor) -> torch.Tensor:
    """Signed distance (...,) of points (..., 3) to the union of pieces (min over pieces)."""
    return PiecesSdf(pieces, points.dtype)(points)
