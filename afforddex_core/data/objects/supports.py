"""What an object stands on in a scene, in the object's frame: the table and the paper's three shelves
(a cylindrical base; a small two-disc shelf for pens and toothbrushes; a headphone stand).
Grasp synthesis keeps the hand out of these; scenes place them; MuJoCo settles the object on them."""

from __future__ import annotations

import numpy as np

from afforddex_core.data.objects.instance import ObjectInstance
from afforddex_core.data.objects.pieces import Piece, box, cylinder

TABLE_HALF = (0.4, 0.4, 0.02)
BASE_RADIUS, BASE_HEIGHT = 0.03, 0.10
HOLDER_RADIUS, HOLDER_TOP = 0.032, 0.04
SUPPORTS = ("table", "base", "penholder", "stand")


def _table(top_z: float) -> Piece:
    return box("table", (0.0, 0.0, top_z - TABLE_HALF[2]), TABLE_HALF)


def support_pieces(obj: ObjectInstance) -> list[Piece]:
    """The support's pieces (part names 'table' and 'shelf'), object frame, the object on top."""
    kind = obj.support
    if kind == "table":
        return [_table(0.0)]
    if kind == "base":
        com = obj.labelled_mesh.mesh.center_mass
        return base_pieces(float(com[0]), float(com[1]))
    if kind == "penholder":
        return penholder_pieces(float(np.max(np.abs(obj.bounds[:, :2]))) + 0.003)
    if kind == "stand":
        band = [p for p in obj.pieces if p.part == "headband"]
        top = min(p.matrix[2, 3] + p.size[0] for p in band if abs(p.matrix[0, 3]) < 0.02) if band else 0.1
        return stand_pieces(float(top - 2 * band[0].size[0]) if band else 0.1)
    raise ValueError(f"unknown support {kind!r}; known: {', '.join(SUPPORTS)}")


def base_pieces(x: float, y: float) -> list[Piece]:
    """The cylindrical base under (x, y), its top at z = 0, on the table."""
    return [cylinder("shelf", (x, y, -BASE_HEIGHT), (x, y, 0.0), BASE_RADIUS), _table(-BASE_HEIGHT)]


def penholder_pieces(hole: float) -> list[Piece]:
    """The two-disc holder with a hole of radius `hole` (under HOLDER_RADIUS) in its top disc, on the table."""
    if not 0 < hole < HOLDER_RADIUS:
        raise ValueError(f"a pen holder's hole must have a radius in (0, {HOLDER_RADIUS}) m, got {hole:.4f}: "
                         "the object is too wide for the holder")
    out = [cylinder("shelf", (0, 0, -0.008), (0, 0, 0.0), HOLDER_RADIUS), _table(-0.008),
           cylinder("shelf", (-HOLDER_RADIUS + 0.004, 0, -0.008), (-HOLDER_RADIUS + 0.004, 0, HOLDER_TOP), 0.004)]
    ring = (HOLDER_RADIUS - hole) / 2
    for a in np.linspace(0, 2 * np.pi, 8, endpoint=False):
        c = (hole + ring) * np.array([np.cos(a), np.sin(a)])
        out.append(box("shelf", (c[0], c[1], HOLDER_TOP - 0.004), (ring, (hole + ring) * 0.42, 0.004), yaw=a))
    return out


def stand_pieces(height: float) -> list[Piece]:
    """The headphone stand: a pole of `height` on a disc, on the table."""
    return [cylinder("shelf", (0, 0, 0.0), (0, 0, height), 0.009), cylinder("shelf", (0, 0, 0.0), (0, 0, 0.006), 0.05),
            _table(0.0)]
