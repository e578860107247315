"""Pieces as MuJoCo geoms: the simulation collides with the exact shapes."""

from __future__ import annotations

import mujoco
import numpy as np

from afforddex_core.data.objects.pieces import Piece
from afforddex_core.geometry.rotations import matrix_to_quat

GEOM_TYPES = {"box": mujoco.mjtGeom.mjGEOM_BOX, "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
              "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE, "sphere": mujoco.mjtGeom.mjGEOM_SPHERE}


def add_piece_geoms(body: mujoco.MjsBody, pieces: list[Piece], friction: float, mass: float | None = None,
                    transform: np.ndarray | None = None) -> None:
    """One geom per piece on `body` (poses moved by `transform`); `mass` is shared by volume."""
    volume = sum(p.volume() for p in pieces)
    for p in pieces:
        m = p.matrix if transform is None else transform @ p.matrix
        g = body.add_geom(type=GEOM_TYPES[p.kind], pos=m[:3, 3], quat=matrix_to_quat(m[:3, :3]), condim=4,
                          friction=[friction, 0.02, 0.001])
        g.size = list(p.size) + [0.0] * (3 - len(p.size))
        if mass is not None:
            g.mass = mass * p.volume() / volume


def add_object_geoms(spec: mujoco.MjSpec, body: mujoco.MjsBody, obj, friction: float,
                     transform: np.ndarray | None = None) -> None:
    """The object's geoms on `body` with its mass: its pieces, or (an imported mesh) each part's convex hull."""
    if obj.pieces:
        add_piece_geoms(body, list(obj.pieces), friction, obj.mass, transform)
        return
    hulls = obj.part_hulls()
    volume = sum(h.volume for _, h in hulls)
    for k, (part, hull) in enumerate(hulls):
        verts = hull.vertices if transform is None else hull.vertices @ transform[:3, :3].T + transform[:3, 3]
        mesh = spec.add_mesh(name=f"{body.name}_{part}_{k}", uservert=verts.ravel().tolist(),
                             userface=hull.faces.ravel().tolist())
        g = body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mesh.name, condim=4,
                          friction=[friction, 0.02, 0.001])
        g.mass = obj.mass * hull.volume / volume
