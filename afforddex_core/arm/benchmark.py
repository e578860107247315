"""IK benchmark: random reachable hand poses in front of the robot, solved from the home pose."""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass

import numpy as np

from afforddex_core.arm.arm_model import ArmModel
from afforddex_core.arm.ik import GraspIk
from afforddex_core.geometry.rotations import matrix_to_axis_angle


@dataclass(frozen=True)
class IkBenchmark:
    poses: int
    solved: int
    within_tolerance: int  # checked by our own forward kinematics, not mink's error
    median_ms: float
    p90_ms: float
    max_position_error_mm: float
    max_rotation_error_deg: float

    @property
    def rate(self) -> float:
        return self.within_tolerance / self.poses


def reachable_poses(count: int, arm: ArmModel, seed: int = 0) -> list[np.ndarray]:
    """Palm poses of random joint configurations, kept when in front of the base and above the table."""
    rng = np.random.default_rng(seed)
    lo, hi = np.maximum(arm.arm.lower, -math.pi), np.minimum(arm.arm.upper, math.pi)
    base = arm.base[:3, 3]
    out: list[np.ndarray] = []
    while len(out) < count:
        pose = arm.palm_pose(rng.uniform(lo, hi))
        p = pose[:3, 3] - base
        if p[0] > 0.2 and 0.05 < p[2] < 0.7 and np.hypot(p[0], p[1]) < 0.8:
            out.append(pose)
    return out


def run(count: int = 500, seed: int = 0, progress=None) -> IkBenchmark:
    arm = ArmModel()
    ik = GraspIk(arm)
    times, ok, solved, pos_errs, rot_errs = [], 0, 0, [], []
    for k, target in enumerate(reachable_poses(count, arm, seed)):
        r = ik.solve(target, np.asarray(arm.home))
        times.append(r.seconds * 1000.0)
        solved += r.solved
        reached = arm.palm_pose(r.q)
        pe = float(np.linalg.norm(reached[:3, 3] - target[:3, 3]))
        re = float(np.linalg.norm(matrix_to_axis_angle(reached[:3, :3].T @ target[:3, :3])))
        inside = bool(np.all(r.q >= arm.arm.lower) and np.all(r.q <= arm.arm.upper))
        if r.solved:
            pos_errs.append(pe)
            rot_errs.append(re)
        ok += r.solved and inside and pe <= 1e-3 and re <= math.radians(1.0)
        if progress:
            progress(k + 1, count)
    times.sort()
    return IkBenchmark(count, solved, ok, statistics.median(times), times[int(0.9 * (len(times) - 1))],
                       1000 * max(pos_errs, default=math.nan), math.degrees(max(rot_errs, default=math.nan)))
