"""A small tabletop scene for demos and tests: a mug (body + handle) on a table."""

from __future__ import annotations

import numpy as np
import trimesh

from afforddex_core.perception.virtual_camera import ScenePart, VirtualScene

MUG_BODY, MUG_HANDLE, TABLE = 1, 2, 0


def mug_parts(radius: float = 0.04, height: float = 0.10, at=(0.0, 0.0, 0.0)) -> list[ScenePart]:
    """A mug standing on z = at[2]: a closed cylindrical body and a torus handle on its +y side."""
    x, y, z = at
    body = trimesh.creation.cylinder(radius=radius, height=height, sections=48)
    body.apply_translation((x, y, z + height / 2))
    handle = trimesh.creation.torus(major_radius=0.028, minor_radius=0.007, major_sections=32, minor_sections=12)
    handle.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (1, 0, 0)))
    handle.apply_translation((x, y + radius + 0.012, z + height / 2))
    return [ScenePart(body, 1, MUG_BODY, (0.85, 0.35, 0.25)), ScenePart(handle, 1, MUG_HANDLE, (0.95, 0.75, 0.2))]


def table_part(size: float = 1.2, thickness: float = 0.03) -> ScenePart:
    top = trimesh.creation.box(extents=(size, size, thickness))
    top.apply_translation((0.0, 0.0, -thickness / 2))
    return ScenePart(top, 0, TABLE, (0.55, 0.45, 0.35), checker=0.05)


def mug_scene(with_table: bool = True) -> VirtualScene:
    return VirtualScene(mug_parts() + ([table_part()] if with_table else []))
