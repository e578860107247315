"""Robot descriptions as data: links with primitive geometry, joints, sites.

One description per robot is the single source of truth; URDF and MJCF are
generated from it (robots/urdf.py, robots/mjcf.py). Conventions follow URDF:
a joint's origin places the child link frame in the parent link frame, the
axis is in the child frame, and the joint rotates the child about it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

import numpy as np

from afforddex_core.geometry.rotations import matrix_to_quat, quat_to_matrix, rpy_to_matrix, transform
from afforddex_core.robots.joints import JointGroup, JointSpec

GeomKind = Literal["box", "capsule", "cylinder", "sphere"]


@dataclass(frozen=True)
class Pose:
    """A rigid transform: translation xyz and rotation as a unit quaternion (w, x, y, z)."""

    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)

    @staticmethod
    def from_rpy(xyz, rpy) -> Pose:
        return Pose(tuple(float(v) for v in xyz), tuple(matrix_to_quat(rpy_to_matrix(rpy))))

    @staticmethod
    def from_quat(xyz, quat) -> Pose:
        q = np.asarray(quat, dtype=float)
        return Pose(tuple(float(v) for v in xyz), tuple(q / np.linalg.norm(q)))

    @cached_property
    def matrix(self) -> np.ndarray:
        """The 4x4 transform (computed once; read-only)."""
        m = transform(quat_to_matrix(self.quat), self.xyz)
        m.setflags(write=False)
        return m


def bounding_radius(kind: GeomKind, size: tuple[float, ...]) -> float:
    """Radius of the smallest sphere about a primitive's origin that holds it (sizes as Geom's)."""
    if kind == "box":
        return float(np.linalg.norm(size))
    if kind == "capsule":
        return float(size[0] + size[1])
    if kind == "cylinder":
        return float(np.hypot(size[0], size[1]))
    return float(size[0])


@dataclass(frozen=True)
class Geom:
    """A primitive in its link's frame. Sizes: box = half extents (3); capsule and
    cylinder = (radius, half length) along the geom's z; sphere = (radius,)."""

    kind: GeomKind
    size: tuple[float, ...]
    pose: Pose = Pose()
    rgba: tuple[float, float, float, float] = (0.6, 0.6, 0.65, 1.0)

    def __post_init__(self) -> None:
        expected = {"box": 3, "capsule": 2, "cylinder": 2, "sphere": 1}[self.kind]
        if len(self.size) != expected or min(self.size) <= 0:
            raise ValueError(f"{self.kind} needs {expected} positive sizes, got {self.size}")

    @property
    def area(self) -> float:
        s = self.size
        if self.kind == "box":
            return 8.0 * (s[0] * s[1] + s[1] * s[2] + s[0] * s[2])
        if self.kind == "sphere":
            return 4.0 * math.pi * s[0] ** 2
        if self.kind == "capsule":
            return 4.0 * math.pi * s[0] ** 2 + 2.0 * math.pi * s[0] * 2.0 * s[1]
        return 2.0 * math.pi * s[0] ** 2 + 2.0 * math.pi * s[0] * 2.0 * s[1]


@dataclass(frozen=True)
class Link:
    name: str
    mass: float = 0.0
    geoms: tuple[Geom, ...] = ()

    def inertia(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """(centre of mass, diagonal inertia) of a solid box bounding the geoms, with the link's mass."""
        if not self.geoms or self.mass <= 0:
            return (0.0, 0.0, 0.0), (1e-6, 1e-6, 1e-6)
        lo, hi = geoms_aabb(self.geoms)
        c, d = (lo + hi) / 2, np.maximum(hi - lo, 1e-3)
        m = self.mass
        diag = (m * (d[1] ** 2 + d[2] ** 2) / 12, m * (d[0] ** 2 + d[2] ** 2) / 12, m * (d[0] ** 2 + d[1] ** 2) / 12)
        return tuple(float(v) for v in c), tuple(float(v) for v in diag)


@dataclass(frozen=True)
class Joint:
    name: str
    parent: str
    child: str
    origin: Pose
    kind: Literal["revolute", "continuous", "fixed"] = "revolute"
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    lower: float = 0.0
    upper: float = 0.0
    velocity: float = 1.0
    effort: float = 1.0

    @property
    def actuated(self) -> bool:
        return self.kind != "fixed"


@dataclass(frozen=True)
class Site:
    """A named frame fixed to a link, e.g. a fingertip point."""

    name: str
    link: str
    pos: tuple[float, float, float]


@dataclass(frozen=True)
class RobotDescription:
    name: str
    root: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    sites: tuple[Site, ...] = ()
    # Link pairs whose collision is ignored (touching by design), beyond parent-child pairs.
    collision_exclusions: tuple[tuple[str, str], ...] = ()
    aliases: dict[str, dict[str, str]] = field(default_factory=dict)  # e.g. {"urdf": {"if_abd": "0"}}

    def __post_init__(self) -> None:
        names = [lk.name for lk in self.links]
        if len(set(names)) != len(names):
            raise ValueError(f"{self.name}: duplicate link names")
        known = set(names)
        for j in self.joints:
            if j.parent not in known or j.child not in known:
                raise ValueError(f"{self.name}: joint {j.name} connects unknown links {j.parent} -> {j.child}")
        children = [j.child for j in self.joints]
        if len(set(children)) != len(children) or self.root in children:
            raise ValueError(f"{self.name}: links must form a tree rooted at {self.root}")
        for s in self.sites:
            if s.link not in known:
                raise ValueError(f"{self.name}: site {s.name} on unknown link {s.link}")

    def link(self, name: str) -> Link:
        for lk in self.links:
            if lk.name == name:
                return lk
        raise KeyError(f"{self.name} has no link '{name}'")

    def children(self, link: str) -> list[Joint]:
        return [j for j in self.joints if j.parent == link]

    def parent_joint(self, link: str) -> Joint | None:
        return next((j for j in self.joints if j.child == link), None)

    @property
    def actuated_joints(self) -> tuple[Joint, ...]:
        return tuple(j for j in self.joints if j.actuated)

    def joint_group(self) -> JointGroup:
        return JointGroup(tuple(JointSpec(j.name, j.lower, j.upper, j.velocity, j.kind == "continuous")
                                for j in self.actuated_joints))

    def tree_order(self) -> list[Link]:
        """Links depth-first from the root, in declaration order of their joints."""
        out: list[Link] = []

        def visit(name: str) -> None:
            out.append(self.link(name))
            for j in self.children(name):
                visit(j.child)

        visit(self.root)
        return out


def geoms_aabb(geoms: tuple[Geom, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned bounds (in the link frame) of a set of geoms."""
    pts = []
    for g in geoms:
        m = g.pose.matrix
        if g.kind == "box":
            corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * g.size
        else:
            r = g.size[0]
            h = g.size[1] if len(g.size) > 1 else 0.0
            corners = np.array([[sx * r, sy * r, sz * (h + (r if g.kind != "cylinder" else 0))]
                                for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        pts.append(corners @ m[:3, :3].T + m[:3, 3])
    allp = np.concatenate(pts)
    return allp.min(axis=0), allp.max(axis=0)
