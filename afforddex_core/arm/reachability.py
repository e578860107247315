"""Can the arm put the palm at a grasp and at its pre-grasp? The planner's reachability check (its ranking
puts grasps that fail it last), with the same IK and back-off as the grasp motion plan."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from afforddex_core.arm.arm_model import ArmModel
from afforddex_core.arm.grasp_plan import pregrasp_palm
from afforddex_core.arm.ik import GraspIk


@dataclass
class ArmReachability:
    arm: ArmModel = field(default_factory=ArmModel)
    approach_distance: float = 0.10  # m: the pre-grasp backs the palm off along its +z (as PlanOptions)
    ik: GraspIk | None = None

    def __post_init__(self) -> None:
        # a cheaper IK than the dispatcher's (8 seeds, 150 iterations): on the demo's 16 grasps the same verdicts
        # in 0.53 s against 1.70 s; a grasp it wrongly misses is only ranked lower, never dropped
        self.ik = self.ik or GraspIk(self.arm, max_iterations=80, seeds=4)

    def __call__(self, world_from_palm: np.ndarray) -> bool:
        """True when IK reaches the pre-grasp pose from home and the grasp pose from there."""
        palm = np.asarray(world_from_palm, dtype=float)
        pre = self.ik.solve(pregrasp_palm(palm, self.approach_distance))
        return bool(pre.solved and self.ik.solve(palm, pre.q).solved)
