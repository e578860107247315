"""The MuJoCo test of a synthesised grasp, as DexGraspNet runs it: the hand fixed in space, its joints
driven a little past the grasp (the squeeze), the object free, gravity along each of the six axis
directions in turn from the same start; held if the object moved less than 2 cm in 0.3 s (the platform notes: a
shorter protocol gives the verdicts of a longer one)."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from afforddex_core.data.objects.instance import ObjectInstance
from afforddex_core.data.objects.mujoco_geoms import add_object_geoms
from afforddex_core.geometry.rotations import matrix_to_quat
from afforddex_core.hand.config import HandConfig
from afforddex_core.robots.registry import get_robot
from afforddex_core.sim.floating_hand import floating_hand_spec
from afforddex_core.sim.twin_scene import TIMESTEP

GRAVITY_DIRECTIONS = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=float)
HOLD_SECONDS, MAX_SHIFT = 0.3, 0.02
OBJECT_FRICTION = 1.0

@dataclass(frozen=True)
class HoldVerdict:
    held: np.ndarray  # (6,) bool per gravity direction
    shift: np.ndarray  # (6,) m the object moved

    @property
    def count(self) -> int:
        return int(self.held.sum())


class HoldTester:
    """One compiled model per (hand, object); `test` runs the six directions for one grasp."""

    def __init__(self, cfg: HandConfig, obj: ObjectInstance) -> None:
        kind, value = next(iter(cfg.model.items()))
        if kind != "builtin":
            raise ValueError("the hold test needs a built-in hand model (MJCF with primitives)")
        desc = get_robot(value)
        spec = floating_hand_spec(desc, cfg.root_link, cfg.joints)
        spec.option.gravity = [0.0, 0.0, 0.0]
        body = spec.worldbody.add_body(name="object")
        body.add_freejoint(name="object_free")
        add_object_geoms(spec, body, obj, OBJECT_FRICTION)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.cfg = cfg
        self.adr = [self.model.joint(n).qposadr[0] for n in cfg.joints]
        self.obj_adr = self.model.joint("object_free").qposadr[0]
        self.obj_body = self.model.body("object").id

    def test(self, rotation: np.ndarray, translation: np.ndarray, q: np.ndarray, target: np.ndarray) -> HoldVerdict:
        """`target`: the joint controllers' target, the squeeze (synthesis/squeeze.py)."""
        steps = int(HOLD_SECONDS / TIMESTEP)
        held, shift = np.zeros(6, bool), np.zeros(6)
        for k, g in enumerate(GRAVITY_DIRECTIONS):
            mujoco.mj_resetData(self.model, self.data)
            self.data.mocap_pos[0], self.data.mocap_quat[0] = translation, matrix_to_quat(rotation)
            self.data.qpos[self.adr] = q
            self.data.qpos[self.obj_adr: self.obj_adr + 7] = [0, 0, 0, 1, 0, 0, 0]
            self.data.ctrl[:] = target
            self.model.opt.gravity[:] = 9.81 * g
            for step in range(steps):
                mujoco.mj_step(self.model, self.data)
                if step % 25 == 24 and np.linalg.norm(self.data.xpos[self.obj_body]) >= MAX_SHIFT:
                    break  # already lost
            shift[k] = float(np.linalg.norm(self.data.xpos[self.obj_body]))
            held[k] = shift[k] < MAX_SHIFT and np.isfinite(shift[k])
        return HoldVerdict(held, shift)
