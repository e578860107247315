"""Collision checks of arm and hand against the table and the scene cloud (python-fcl)."""

from __future__ import annotations

from dataclasses import dataclass, field

import fcl
import numpy as np

from afforddex_core.robots.description import Geom, RobotDescription

# Links that rest on or next to the table by design: the arm base and its first link.
TABLE_EXEMPT = ("base_link", "shoulder_link")


@dataclass(frozen=True)
class Table:
    """A box whose top face is at `top_z`; the arm base stands on it."""

    top_z: float = 0.0
    center_xy: tuple[float, float] = (0.0, 0.0)
    size_xy: tuple[float, float] = (2.0, 2.0)
    thickness: float = 0.05


@dataclass(frozen=True)
class Collision:
    link: str
    other: str  # "table" or "scene cloud"


def _fcl_geometry(g: Geom):
    if g.kind == "box":
        return fcl.Box(*(2.0 * np.asarray(g.size[:3])))
    if g.kind == "capsule":
        return fcl.Capsule(g.size[0], 2.0 * g.size[1])
    if g.kind == "cylinder":
        return fcl.Cylinder(g.size[0], 2.0 * g.size[1])
    if g.kind == "sphere":
        return fcl.Sphere(g.size[0])
    raise ValueError(f"unsupported geom kind {g.kind}")


@dataclass
class CollisionWorld:
    """The robot's collision geoms, the table, and the scene cloud as 1 cm voxels."""

    robot: RobotDescription
    table: Table | None = field(default_factory=Table)
    cloud: np.ndarray | None = None  # (N, 3) world points
    voxel: float = 0.01
    clearance: float = 0.0  # extra margin above the table (m)

    def __post_init__(self) -> None:
        self._links = [(link.name, [(g, fcl.CollisionObject(_fcl_geometry(g))) for g in link.geoms])
                       for link in self.robot.links if link.geoms]
        self._table = None
        if self.table is not None:
            t = self.table
            box = fcl.Box(t.size_xy[0], t.size_xy[1], t.thickness)
            center = np.array([t.center_xy[0], t.center_xy[1], t.top_z + self.clearance - t.thickness / 2])
            self._table = fcl.CollisionObject(box, fcl.Transform(center))
        self._cloud = None
        if self.cloud is not None and len(self.cloud):
            pts = np.asarray(self.cloud, dtype=float)
            if self.table is not None:
                pts = pts[pts[:, 2] > self.table.top_z + 0.5 * self.voxel]  # the table is the box above
            keys = np.unique(np.floor(pts / self.voxel).astype(np.int64), axis=0)
            objects = [fcl.CollisionObject(fcl.Box(self.voxel, self.voxel, self.voxel),
                                           fcl.Transform((k + 0.5) * self.voxel)) for k in keys]
            if objects:
                self._cloud = fcl.DynamicAABBTreeCollisionManager()
                self._cloud.registerObjects(objects)
                self._cloud.setup()

    def check(self, poses: dict[str, np.ndarray], cloud_exempt: set[str] | frozenset[str] = frozenset()
              ) -> Collision | None:
        """The first link in collision for these link poses, or None. Links in `cloud_exempt` may touch the
        cloud (the grasp contact itself)."""
        request = fcl.CollisionRequest()
        for name, geoms in self._links:
            world = poses[name]
            for g, obj in geoms:
                m = world @ g.pose.matrix
                obj.setTransform(fcl.Transform(m[:3, :3], m[:3, 3]))
                if self._table is not None and name not in TABLE_EXEMPT:
                    if fcl.collide(obj, self._table, request, fcl.CollisionResult()):
                        return Collision(name, "table")
                if self._cloud is not None and name not in cloud_exempt:
                    data = fcl.CollisionData(request, fcl.CollisionResult())
                    self._cloud.collide(obj, data, fcl.defaultCollisionCallback)
                    if data.result.is_collision:
                        return Collision(name, "scene cloud")
        return None
