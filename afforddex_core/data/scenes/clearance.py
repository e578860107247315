"""Does a grasp's hand or wrist hit the table or shelf? (python-fcl, exact primitives on both sides)."""

from __future__ import annotations

import fcl
import numpy as np

from afforddex_core.data.objects.pieces import Piece
from afforddex_core.data.synthesis.hand_frames import GraspFrame
from afforddex_core.hand.link_geometry import LinkShape


def _fcl_shape(kind: str, size) -> fcl.CollisionGeometry:
    if kind == "box":
        return fcl.Box(*(2.0 * np.asarray(size[:3])))
    if kind == "capsule":
        return fcl.Capsule(size[0], 2.0 * size[1])
    if kind == "cylinder":
        return fcl.Cylinder(size[0], 2.0 * size[1])
    if kind == "sphere":
        return fcl.Sphere(size[0])
    raise ValueError(f"no fcl shape for {kind!r}")


def _segment_pose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    z = (b - a) / np.linalg.norm(b - a)
    x = np.cross([0.0, 1.0, 0.0] if abs(z[1]) < 0.9 else [1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = np.stack([x, np.cross(z, x), z], axis=1), (a + b) / 2
    return m


class SupportClearance:
    """The support's pieces as one fcl manager; `hits` tests a posed hand (its link shapes) and its wrist."""

    def __init__(self, support: list[Piece], shapes: list[LinkShape], link_names: list[str], frame: GraspFrame) -> None:
        objects = []
        for p in support:
            m = p.matrix
            objects.append(fcl.CollisionObject(_fcl_shape(p.kind, p.size), fcl.Transform(m[:3, :3], m[:3, 3])))
        self.manager = fcl.DynamicAABBTreeCollisionManager()
        self.manager.registerObjects(objects)
        self.manager.setup()
        self.hand = [(link_names.index(s.link), s.pose, fcl.CollisionObject(_fcl_shape(s.kind, s.size)))
                     for s in shapes]
        a, b, r = frame.wrist
        self.wrist_local = _segment_pose(np.asarray(a, float), np.asarray(b, float))
        self.wrist = fcl.CollisionObject(fcl.Capsule(r, float(np.linalg.norm(np.subtract(b, a)))))

    def _collides(self, obj: fcl.CollisionObject, world: np.ndarray) -> bool:
        obj.setTransform(fcl.Transform(world[:3, :3], world[:3, 3]))
        data = fcl.CollisionData(fcl.CollisionRequest(), fcl.CollisionResult())
        self.manager.collide(obj, data, fcl.defaultCollisionCallback)
        return bool(data.result.is_collision)

    def hits(self, links: np.ndarray) -> str | None:
        """links: (L, 4, 4) world poses in the hand model's link order (index 0 the root). The part hit first
        ('hand' or 'wrist'), or None when clear."""
        for index, local, obj in self.hand:
            if self._collides(obj, links[index] @ local):
                return "hand"
        return "wrist" if self._collides(self.wrist, links[0] @ self.wrist_local) else None
