"""Per-link geometry of a hand, from a built-in description or an external URDF/MJCF.

Every shape becomes a `LinkShape`: a primitive (box, capsule, cylinder,
sphere; analytic signed distance) or a mesh (surface sampling; its oriented
bounding box stands in for signed distance).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from afforddex_core.geometry.rotations import quat_to_matrix, rpy_to_matrix, transform
from afforddex_core.robots.description import RobotDescription


@dataclass(frozen=True)
class LinkShape:
    link: str
    kind: str  # box | capsule | cylinder | sphere (sizes as in robots/description.py)
    size: tuple[float, ...]
    pose: np.ndarray  # (4, 4) in the link frame
    mesh: trimesh.Trimesh | None = None  # only for meshes: vertices in the shape frame (pose applies)
    rgba: tuple[float, float, float, float] = (0.6, 0.6, 0.65, 1.0)

    def trimesh(self) -> trimesh.Trimesh:
        """The shape as a mesh in the link frame."""
        if self.mesh is not None:
            m = self.mesh.copy()
        elif self.kind == "box":
            m = trimesh.creation.box(extents=2 * np.asarray(self.size))
        elif self.kind == "capsule":
            m = trimesh.creation.capsule(height=2 * self.size[1], radius=self.size[0], count=[12, 12])
        elif self.kind == "cylinder":
            m = trimesh.creation.cylinder(radius=self.size[0], height=2 * self.size[1], sections=16)
        else:
            m = trimesh.creation.icosphere(subdivisions=2, radius=self.size[0])
        m.apply_transform(self.pose)
        m.visual.face_colors = (np.asarray(self.rgba) * 255).astype(np.uint8)
        return m


def from_description(desc: RobotDescription) -> list[LinkShape]:
    return [LinkShape(link.name, g.kind, g.size, g.pose.matrix, None, g.rgba) for link in desc.links for g in link.geoms]


def _origin(el: ET.Element | None) -> np.ndarray:
    if el is None:
        return np.eye(4)
    xyz = [float(v) for v in el.get("xyz", "0 0 0").split()]
    rpy = [float(v) for v in el.get("rpy", "0 0 0").split()]
    return transform(rpy_to_matrix(rpy), xyz)


def _resolve(filename: str, base: Path) -> Path:
    if filename.startswith("package://"):
        rel = filename[len("package://"):].split("/", 1)[1] if "/" in filename[len("package://"):] else filename
        for root in (base, *base.parents):
            if (root / rel).is_file():
                return root / rel
        raise FileNotFoundError(f"cannot resolve {filename} relative to {base}")
    path = Path(filename[len("file://"):] if filename.startswith("file://") else filename)
    return path if path.is_absolute() else base / path


def from_urdf_file(path: Path, use: str = "collision") -> list[LinkShape]:
    """Shapes of a URDF's <collision> (or <visual>) elements; meshes are loaded with trimesh."""
    root = ET.parse(path).getroot()
    shapes: list[LinkShape] = []
    for link in root.findall("link"):
        for el in link.findall(use):
            geom = el.find("geometry")
            if geom is None or len(geom) == 0:
                continue
            g, pose = geom[0], _origin(el.find("origin"))
            if g.tag == "box":
                size = tuple(float(v) / 2 for v in g.get("size").split())
                shapes.append(LinkShape(link.get("name"), "box", size, pose))
            elif g.tag == "cylinder":
                shapes.append(LinkShape(link.get("name"), "cylinder",
                                        (float(g.get("radius")), float(g.get("length")) / 2), pose))
            elif g.tag == "sphere":
                shapes.append(LinkShape(link.get("name"), "sphere", (float(g.get("radius")),), pose))
            elif g.tag == "mesh":
                mesh = trimesh.load(_resolve(g.get("filename"), path.parent), force="mesh")
                scale = [float(v) for v in g.get("scale", "1 1 1").split()]
                mesh.apply_scale(scale)
                shapes.append(_mesh_shape(link.get("name"), mesh, pose))
            else:
                raise ValueError(f"{path}: unsupported geometry <{g.tag}> in link {link.get('name')}")
    return shapes


def _mesh_shape(link: str, mesh: trimesh.Trimesh, pose: np.ndarray) -> LinkShape:
    """A mesh shape; its size is the half extents of its oriented bounding box (for signed distance)."""
    obb = mesh.bounding_box_oriented
    to_obb = np.linalg.inv(obb.primitive.transform)
    local = mesh.copy()
    local.apply_transform(to_obb)
    return LinkShape(link, "box", tuple(np.asarray(obb.primitive.extents) / 2), pose @ obb.primitive.transform, local)


def from_mjcf_file(path: Path) -> list[LinkShape]:
    """Shapes of an MJCF's geoms, read through MuJoCo itself (meshes included), per body."""
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(path))
    kinds = {int(mujoco.mjtGeom.mjGEOM_BOX): "box", int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
             int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder", int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere"}
    shapes: list[LinkShape] = []
    for g in range(model.ngeom):
        body = model.body(int(model.geom_bodyid[g])).name
        if body == "world":
            continue
        pose = transform(quat_to_matrix(model.geom_quat[g]), model.geom_pos[g])
        gtype = int(model.geom_type[g])
        if gtype == int(mujoco.mjtGeom.mjGEOM_MESH):
            mid = int(model.geom_dataid[g])
            start, count = model.mesh_vertadr[mid], model.mesh_vertnum[mid]
            fstart, fcount = model.mesh_faceadr[mid], model.mesh_facenum[mid]
            mesh = trimesh.Trimesh(model.mesh_vert[start:start + count].copy(),
                                   model.mesh_face[fstart:fstart + fcount].copy(), process=False)
            shapes.append(_mesh_shape(body, mesh, pose))
        elif gtype in kinds:
            n = {"box": 3, "capsule": 2, "cylinder": 2, "sphere": 1}[kinds[gtype]]
            shapes.append(LinkShape(body, kinds[gtype], tuple(float(v) for v in model.geom_size[g][:n]), pose))
    return shapes
