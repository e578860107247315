"""Collision checks of arm and hand against the table and the scene cloud (python-fcl).

`first_collision` checks many configurations of a path at once: a geom goes to fcl only where cheap, conservative
bounds allow a contact (its lowest point at or below the table top; a voxel centre within its bounding sphere plus
a voxel's half diagonal), so it finds what `check` finds, configuration by configuration, about ten times faster.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import fcl
import numpy as np
from scipy.spatial import cKDTree

from afforddex_core.robots.description import Geom, RobotDescription, bounding_radius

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


_SLACK = 1e-6  # m added to the bounds, for rounding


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


def _lowest_point_terms(g: Geom) -> tuple[np.ndarray, float, bool]:
    """(half extents along the geom's own axes, radius, whether the radius lies across its z axis, as a
    cylinder's does): its lowest world z at pose m is m_z - |R_z| . extents - radius * (sqrt(1 - R_zz^2) if across
    else 1), with R_z the world-z row of m's rotation."""
    if g.kind == "box":
        return np.asarray(g.size, dtype=float), 0.0, False
    if g.kind == "sphere":
        return np.zeros(3), float(g.size[0]), False
    radius, half = g.size
    return np.array([0.0, 0.0, half]), float(radius), g.kind == "cylinder"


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
        # every geom in check's order, with what first_collision's bounds need
        self._geoms = [(name, g, obj) for name, geoms in self._links for g, obj in geoms]
        self._offsets = np.stack([g.pose.matrix for _, g, _ in self._geoms])  # (G, 4, 4) in the link's frame
        terms = [_lowest_point_terms(g) for _, g, _ in self._geoms]
        self._extents = np.stack([t[0] for t in terms])
        self._radii = np.array([t[1] for t in terms])
        self._across = np.array([t[2] for t in terms])
        self._on_table = np.array([name not in TABLE_EXEMPT for name, _, _ in self._geoms])
        self._reach = np.array([bounding_radius(g.kind, g.size) for _, g, _ in self._geoms]) + 0.5 * np.sqrt(3.0) * self.voxel + _SLACK
        self._table = None
        if self.table is not None:
            t = self.table
            box = fcl.Box(t.size_xy[0], t.size_xy[1], t.thickness)
            center = np.array([t.center_xy[0], t.center_xy[1], t.top_z + self.clearance - t.thickness / 2])
            self._table = fcl.CollisionObject(box, fcl.Transform(center))
        self._cloud = None
        self._voxel_centres: cKDTree | None = None
        if self.cloud is not None and len(self.cloud):
            pts = np.asarray(self.cloud, dtype=float)
            if self.table is not None:
                pts = pts[pts[:, 2] > self.table.top_z + 0.5 * self.voxel]  # the table is the box above
            keys = np.unique(np.floor(pts / self.voxel).astype(np.int64), axis=0)
            self._voxel_centres = cKDTree((keys + 0.5) * self.voxel) if len(keys) else None
            objects = [fcl.CollisionObject(fcl.Box(self.voxel, self.voxel, self.voxel),
                                           fcl.Transform((k + 0.5) * self.voxel)) for k in keys]
            if objects:
                self._cloud = fcl.DynamicAABBTreeCollisionManager()
                self._cloud.registerObjects(objects)
                self._cloud.setup()

    def first_collision(self, poses: dict[str, np.ndarray], cloud_exempt: set[str] | frozenset[str] = frozenset()
                        ) -> tuple[int, Collision] | None:
        """(index, collision) of the first of K configurations in collision, given every link's world poses
        (K, 4, 4), or None: the same verdict as `check` on each configuration in turn."""
        m = np.stack([poses[name] for name, _, _ in self._geoms], axis=1) @ self._offsets  # (K, G, 4, 4)
        # candidates[configuration, geom]: pairs the bounds cannot rule out
        table_hits = np.zeros(m.shape[:2], dtype=bool)
        if self._table is not None:
            up = m[..., 2, :3]  # each geom's world-z row of its rotation
            across = np.where(self._across, np.sqrt(np.clip(1.0 - up[..., 2] ** 2, 0.0, 1.0)), 1.0)
            lowest = m[..., 2, 3] - np.einsum("kgi,gi->kg", np.abs(up), self._extents) - self._radii * across
            table_hits = self._on_table & (lowest <= self.table.top_z + self.clearance + _SLACK)
        cloud_hits = np.zeros(m.shape[:2], dtype=bool)
        if self._voxel_centres is not None:
            centres = m[..., :3, 3]
            lo, hi = self._voxel_centres.mins, self._voxel_centres.maxes
            box_gap = np.linalg.norm(np.maximum(np.maximum(lo - centres, centres - hi), 0.0), axis=-1)
            exempt = np.array([name in cloud_exempt for name, _, _ in self._geoms])
            near_box = ~exempt & (box_gap <= self._reach)  # the k-d tree only for geoms near the cloud's box
            distance, _ = self._voxel_centres.query(centres[near_box], distance_upper_bound=float(self._reach.max()))
            cloud_hits[near_box] = distance <= np.broadcast_to(self._reach, near_box.shape)[near_box]
        request = fcl.CollisionRequest()
        for i in np.flatnonzero(table_hits.any(axis=1) | cloud_hits.any(axis=1)):
            for j in np.flatnonzero(table_hits[i] | cloud_hits[i]):  # in check's order: geoms, then table, cloud
                name, _, obj = self._geoms[j]
                obj.setTransform(fcl.Transform(m[i, j, :3, :3], m[i, j, :3, 3]))
                if table_hits[i, j] and fcl.collide(obj, self._table, request, fcl.CollisionResult()):
                    return int(i), Collision(name, "table")
                if cloud_hits[i, j]:
                    data = fcl.CollisionData(request, fcl.CollisionResult())
                    self._cloud.collide(obj, data, fcl.defaultCollisionCallback)
                    if data.result.is_collision:
                        return int(i), Collision(name, "scene cloud")
        return None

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
