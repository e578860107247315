"""The twin at run time: joint-position control of arm and hand, object pose, real-time factor."""

from __future__ import annotations

import time
from dataclasses import dataclass

import mujoco
import numpy as np

from afforddex_core.sim.twin_scene import TwinScene


@dataclass(frozen=True)
class TwinState:
    time: float
    arm_q: np.ndarray
    arm_qd: np.ndarray
    hand_q: np.ndarray
    hand_qd: np.ndarray
    object_pose: np.ndarray | None  # (7,) xyz + quaternion wxyz, or None without an object


class Twin:
    def __init__(self, scene: TwinScene | None = None, arm_q: np.ndarray | None = None,
                 hand_q: np.ndarray | None = None) -> None:
        self.scene = scene or TwinScene()
        self.model = self.scene.build()
        self.data = mujoco.MjData(self.model)
        arm, hand = self.scene.arm.arm, self.scene.arm.hand
        self._arm_q = [self.model.joint(n).qposadr[0] for n in arm.names]
        self._arm_v = [self.model.joint(n).dofadr[0] for n in arm.names]
        self._hand_q = [self.model.joint(n).qposadr[0] for n in hand.names]
        self._hand_v = [self.model.joint(n).dofadr[0] for n in hand.names]
        self._arm_u = [self.model.actuator(f"{n}_act").id for n in arm.names]
        self._hand_u = [self.model.actuator(f"{n}_act").id for n in hand.names]
        self._object = self.model.body(self.scene.obj.name).id if self.scene.obj is not None else None
        self.reset(np.asarray(self.scene.arm.home) if arm_q is None else arm_q,
                   np.zeros(len(hand)) if hand_q is None else hand_q)
        self.wall_s = 0.0

    @property
    def timestep(self) -> float:
        return float(self.model.opt.timestep)

    def reset(self, arm_q: np.ndarray, hand_q: np.ndarray) -> None:
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self._arm_q] = arm_q
        self.data.qpos[self._hand_q] = hand_q
        self.set_targets(arm_q, hand_q)
        mujoco.mj_forward(self.model, self.data)

    def reset_scene(self, arm_q: np.ndarray, hand_q: np.ndarray) -> None:
        """Arm and hand to `arm_q`, `hand_q` at rest and the object back at its start pose; the clock runs on
        (a node keeping pace with the wall clock keeps its footing)."""
        now = self.data.time
        self.reset(arm_q, hand_q)
        self.data.time = now

    def set_targets(self, arm_q: np.ndarray | None = None, hand_q: np.ndarray | None = None) -> None:
        if arm_q is not None:
            self.data.ctrl[self._arm_u] = arm_q
        if hand_q is not None:
            self.data.ctrl[self._hand_u] = hand_q

    def step(self, seconds: float) -> None:
        start = time.perf_counter()
        for _ in range(max(1, int(round(seconds / self.timestep)))):
            mujoco.mj_step(self.model, self.data)
        self.wall_s += time.perf_counter() - start

    def state(self) -> TwinState:
        d = self.data
        pose = None
        if self._object is not None:
            pose = np.r_[d.xpos[self._object], d.xquat[self._object]].copy()
        return TwinState(float(d.time), d.qpos[self._arm_q].copy(), d.qvel[self._arm_v].copy(),
                         d.qpos[self._hand_q].copy(), d.qvel[self._hand_v].copy(), pose)

    def hand_torques(self) -> np.ndarray:
        """The hand servos' torques (N m), in the hand group's order."""
        return self.data.actuator_force[self._hand_u].copy()

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second of stepping so far."""
        return float(self.data.time) / self.wall_s if self.wall_s > 0 else float("inf")
