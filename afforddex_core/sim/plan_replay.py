"""A plan's grasps executed on the twin one by one, each on a fresh scene: which would lift the object?

Each grasp is first given the execution check the planner ranks with (arm/reachability.py: the whole motion
from home against the table and the plan's cloud, and the pre-shape it would send); a grasp the check refuses is
reported with the reason and not executed. Used to find out why a demo run did not lift its mug
(`afforddex execute-plan`).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from afforddex_core.arm.arm_model import ArmModel
from afforddex_core.arm.collision import Table
from afforddex_core.arm.grasp_plan import GraspGoal, GraspPlanner, PlanError
from afforddex_core.arm.reachability import ArmReachability
from afforddex_core.sim.execute import execute_grasp
from afforddex_core.sim.objects import SimObject
from afforddex_core.sim.twin import Twin
from afforddex_core.sim.twin_scene import TwinScene
from afforddex_core.viewer.plan_file import PlanView


@dataclass(frozen=True)
class ReplayedGrasp:
    rank: int  # 1 = the plan's best
    score: float
    refused: str  # the execution check's reason ("" when executed)
    lifted: bool = False
    min_rise: float = 0.0  # m, lowest object rise over the hold


def replay_plan(plan: PlanView, obj: SimObject, arm: ArmModel | None = None, count: int | None = None,
                table: Table | None = None) -> Iterator[ReplayedGrasp]:
    """The first `count` grasps of `plan` (all when None), in rank order, each on a fresh twin holding `obj`."""
    arm = arm or ArmModel()
    if plan.joints.ndim != 2 or plan.joints.shape[1] != len(arm.hand):
        raise ValueError(f"the twin drives the LEAP Hand's {len(arm.hand)} joints; the plan's grasps have "
                         f"{plan.joints.shape[-1] if plan.joints.ndim == 2 else 0}")
    check = ArmReachability(arm, table=table or Table()).scene(np.asarray(plan.points, dtype=float))
    planner = GraspPlanner(arm)  # one IK for every grasp, as grasp_dispatch keeps one
    for i in range(len(plan.rotations) if count is None else min(count, len(plan.rotations))):
        pose = np.eye(4)
        pose[:3, :3], pose[:3, 3] = plan.rotations[i], plan.translations[i]
        joints = np.asarray(plan.joints[i], dtype=float)
        verdict = check(pose, joints)
        if verdict.note:
            yield ReplayedGrasp(i + 1, float(plan.scores[i]), verdict.note)
            continue
        try:
            run = execute_grasp(Twin(TwinScene(obj, arm)), GraspGoal(pose, joints, verdict.pregrasp_q), planner)
        except PlanError as err:  # the check passed with the same planner: only a scene difference gets here
            yield ReplayedGrasp(i + 1, float(plan.scores[i]), str(err))
            continue
        yield ReplayedGrasp(i + 1, float(plan.scores[i]), "", run.lifted, run.min_rise)
