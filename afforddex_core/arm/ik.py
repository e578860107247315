"""Inverse kinematics of the Gen3 for a hand (palm) pose, with mink, from several seeds."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import cached_property

import mink
import mujoco
import numpy as np

from afforddex_core.arm.arm_model import ArmModel
from afforddex_core.robots.gen3 import GEN3
from afforddex_core.robots.mjcf import to_mjcf

POSITION_TOLERANCE = 1e-3  # m
ROTATION_TOLERANCE = math.radians(1.0)


@dataclass(frozen=True)
class IkResult:
    q: np.ndarray  # six arm joints (rad); the best attempt even when not solved
    solved: bool
    position_error: float  # m
    rotation_error: float  # rad
    iterations: int
    seconds: float
    seeds_tried: int

    @property
    def reason(self) -> str:
        if self.solved:
            return "solved"
        return (f"no IK solution within {POSITION_TOLERANCE * 1e3:.0f} mm / {math.degrees(ROTATION_TOLERANCE):.0f} deg "
                f"(best {self.position_error * 1e3:.1f} mm, {math.degrees(self.rotation_error):.1f} deg "
                f"after {self.seeds_tried} seeds)")


class GraspIk:
    """Palm pose (world) -> six arm joints within limits, nearest the current state."""

    def __init__(self, arm: ArmModel | None = None, max_iterations: int = 150, seeds: int = 8,
                 rng_seed: int = 0) -> None:
        self.arm = arm or ArmModel()
        self.max_iterations = max_iterations
        self.seeds = seeds
        self._rng = np.random.default_rng(rng_seed)
        self.model = mujoco.MjModel.from_xml_string(to_mjcf(GEN3, actuators=False))
        for j in range(self.model.njnt):  # continuous joints carry ros2_control's +-2 pi cap
            if not self.model.jnt_limited[j]:
                self.model.jnt_limited[j] = 1
                self.model.jnt_range[j] = (-2 * math.pi, 2 * math.pi)
        self.configuration = mink.Configuration(self.model)
        self.task = mink.FrameTask("tool", "site", position_cost=1.0, orientation_cost=0.3, lm_damping=1e-4)
        self.limits = [mink.ConfigurationLimit(self.model, gain=0.5)]

    @cached_property
    def _lower_upper(self) -> tuple[np.ndarray, np.ndarray]:
        return self.arm.arm.lower, self.arm.arm.upper

    def solve(self, world_from_palm: np.ndarray, q_current: np.ndarray | None = None) -> IkResult:
        start = time.perf_counter()
        q_current = np.asarray(self.arm.home if q_current is None else q_current, dtype=float)
        target = mink.SE3.from_matrix(self.arm.tool_target(np.asarray(world_from_palm, dtype=float)))
        self.task.set_target(target)
        best: tuple[float, np.ndarray, float, float] | None = None  # (distance to current, q, pos err, rot err)
        closest_fail: tuple[float, np.ndarray, float, float] | None = None
        iterations = tried = 0
        for seed in self._seeds(q_current):
            tried += 1
            q, pos_err, rot_err, its = self._descend(seed)
            iterations += its
            if pos_err <= POSITION_TOLERANCE and rot_err <= ROTATION_TOLERANCE:
                q = self._nearest_equivalent(q, q_current)
                d = float(np.linalg.norm(q - q_current))
                if best is None or d < best[0]:
                    best = (d, q, pos_err, rot_err)
                if tried >= 2 and best is not None:  # the current state and one more seed: enough to prefer near
                    break
            elif closest_fail is None or pos_err + 0.1 * rot_err < closest_fail[2] + 0.1 * closest_fail[3]:
                closest_fail = (0.0, q, pos_err, rot_err)
        pick = best or closest_fail
        return IkResult(pick[1], best is not None, pick[2], pick[3], iterations, time.perf_counter() - start, tried)

    def reachable(self, world_from_palm: np.ndarray, q_current: np.ndarray | None = None) -> bool:
        return self.solve(world_from_palm, q_current).solved

    def _seeds(self, q_current: np.ndarray):
        lo, hi = self._lower_upper
        yield np.clip(q_current, lo, hi)
        yield np.asarray(self.arm.home, dtype=float)
        for _ in range(self.seeds - 2):
            yield self._rng.uniform(np.maximum(lo, -math.pi), np.minimum(hi, math.pi))

    def _descend(self, seed: np.ndarray) -> tuple[np.ndarray, float, float, int]:
        cfg = self.configuration
        cfg.update(seed.copy())
        dt = 0.1
        pos_err = rot_err = math.inf
        for it in range(1, self.max_iterations + 1):
            err = self.task.compute_error(cfg)
            pos_err, rot_err = float(np.linalg.norm(err[:3])), float(np.linalg.norm(err[3:]))
            if pos_err <= 0.2 * POSITION_TOLERANCE and rot_err <= 0.2 * ROTATION_TOLERANCE:
                return cfg.q.copy(), pos_err, rot_err, it
            vel = mink.solve_ik(cfg, [self.task], dt, solver="daqp", damping=1e-5, limits=self.limits)
            cfg.integrate_inplace(vel, dt)
        err = self.task.compute_error(cfg)
        return cfg.q.copy(), float(np.linalg.norm(err[:3])), float(np.linalg.norm(err[3:])), self.max_iterations

    def _nearest_equivalent(self, q: np.ndarray, q_current: np.ndarray) -> np.ndarray:
        """Continuous joints: the 2 pi-equivalent angle nearest the current one, within limits."""
        lo, hi = self._lower_upper
        out = q.copy()
        for j, spec in enumerate(self.arm.arm.joints):
            if spec.continuous:
                k = np.round((q_current[j] - q[j]) / (2 * math.pi))
                candidate = q[j] + 2 * math.pi * k
                if lo[j] <= candidate <= hi[j]:
                    out[j] = candidate
        return out
