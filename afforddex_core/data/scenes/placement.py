"""Where an object stands in a scene: on its support, turned by quarter turns about z, settled by MuJoCo.

Scene frame: the table top at z = 0, the support's axis at the origin. A quarter turn changes which
world direction a grasp comes from; the grasps' labels are turned with it.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from afforddex_core.data.objects.instance import ObjectInstance
from afforddex_core.data.objects.mujoco_geoms import add_object_geoms, add_piece_geoms
from afforddex_core.data.objects.pieces import Piece
from afforddex_core.data.objects.supports import support_pieces
from afforddex_core.geometry.rotations import matrix_to_quat, quat_to_matrix
from afforddex_core.sim.twin_scene import TABLE_FRICTION, TIMESTEP

SETTLE_SECONDS = 1.0
MAX_DROP = 0.02  # m: an object that sinks further fell off its support


class UnstableObject(ValueError):
    """The object does not stay on its support."""


@dataclass(frozen=True)
class Placement:
    scene_from_object: np.ndarray  # (4, 4) the settled object
    support: list[Piece]  # scene frame
    quarter_turns: int


def _turn(quarter_turns: int, lift: float) -> np.ndarray:
    a = quarter_turns * np.pi / 2
    m = np.eye(4)
    m[:2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
    m[2, 3] = lift
    return np.round(m, 12)


def place(obj: ObjectInstance, quarter_turns: int) -> Placement:
    """Stand `obj` on its support, turned, and let it settle for 1 s."""
    pieces = support_pieces(obj)
    table_top = max(p.matrix[2, 3] + p.size[2] for p in pieces if p.part == "table")
    scene_from_canonical = _turn(quarter_turns, -table_top)
    spec = mujoco.MjSpec()
    spec.option.timestep = TIMESTEP
    add_piece_geoms(spec.worldbody, pieces, TABLE_FRICTION, transform=scene_from_canonical)
    body = spec.worldbody.add_body(name="object", pos=scene_from_canonical[:3, 3],
                                   quat=matrix_to_quat(scene_from_canonical[:3, :3]))
    body.add_freejoint()
    add_object_geoms(spec, body, obj, 1.0)
    model = spec.compile()
    data = mujoco.MjData(model)
    for _ in range(int(SETTLE_SECONDS / TIMESTEP)):
        mujoco.mj_step(model, data)
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = quat_to_matrix(data.xquat[1]), data.xpos[1]
    drop = scene_from_canonical[2, 3] - pose[2, 3]
    if not np.all(np.isfinite(pose)) or drop > MAX_DROP:
        raise UnstableObject(f"{obj.name} does not stay on its {obj.support} (sank {100 * drop:.1f} cm)")
    return Placement(pose, [p.moved(scene_from_canonical) for p in pieces], quarter_turns)
