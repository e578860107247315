"""Execute a grasp on the twin without ROS: plan, track the motion, hold, judge the lift."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from afforddex_core.arm.collision import CollisionWorld, Table
from afforddex_core.arm.grasp_plan import GraspGoal, GraspMotion, GraspPlanner
from afforddex_core.sim.twin import Twin

MIN_LIFT, HOLD_S = 0.03, 2.0


@dataclass(frozen=True)
class ExecutionResult:
    lifted: bool
    min_rise: float  # m, lowest object rise during the hold
    max_tracking_error: float  # rad, arm joints
    duration: float  # s of motion
    real_time_factor: float
    phases: list[tuple[str, float]]  # (phase, start time)


def run_motion(twin: Twin, motion: GraspMotion, on_phase: Callable[[str, float], None] | None = None) -> float:
    """Track the motion at the twin's control rate; the largest arm tracking error (rad)."""
    times, q, _ = motion.samples()
    n_arm = motion.arm_joints
    t0, worst, phase = twin.data.time, 0.0, ""
    dt = twin.timestep * 5  # 100 Hz control, like the drivers
    t = 0.0
    while t <= motion.duration + 1e-9:
        target = np.array([np.interp(t, times, q[:, j]) for j in range(q.shape[1])])
        now = motion.phase_at(t)
        if now != phase and on_phase:
            on_phase(now, t)
        phase = now
        twin.set_targets(target[:n_arm], target[n_arm:])
        twin.step(dt)
        t = twin.data.time - t0
        worst = max(worst, float(np.max(np.abs(twin.state().arm_q - target[:n_arm]))))
    return worst


def execute_grasp(twin: Twin, goal: GraspGoal, planner: GraspPlanner | None = None,
                  on_phase: Callable[[str, float], None] | None = None) -> ExecutionResult:
    planner = planner or GraspPlanner(twin.scene.arm)
    start = twin.state()
    world = CollisionWorld(twin.scene.arm.description, Table())
    motion = planner.plan(goal, start.arm_q, start.hand_q, world)
    z0 = start.object_pose[2] if start.object_pose is not None else 0.0
    phases: list[tuple[str, float]] = []

    def note(phase: str, t: float) -> None:
        phases.append((phase, t))
        if on_phase:
            on_phase(phase, t)

    error = run_motion(twin, motion, note)
    rises = []
    for _ in range(int(HOLD_S / 0.01)):
        twin.step(0.01)
        pose = twin.state().object_pose
        rises.append((pose[2] - z0) if pose is not None else 0.0)
    min_rise = float(min(rises)) if rises else 0.0
    return ExecutionResult(min_rise >= MIN_LIFT, min_rise, error, motion.duration, twin.real_time_factor, phases)
