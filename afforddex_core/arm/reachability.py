"""Can the arm execute a grasp? The planner's execution check (its ranking puts grasps that fail it last).

For one scene cloud, `ArmReachability.scene` gives a check of each grasp (palm pose and hand joints) that returns
a Verdict: "" when the arm can execute it, else why not, and the pre-shape to send with it. With `motion` (the
default) the check plans the grasp's whole motion as grasp_dispatch does (from the arm's measured joints when
given, else its home pose, with the hand open: approach, pre-grasp, closing, squeeze, lift) against the table and
the cloud, for each pre-shape of `pregrasp_fractions` in turn while the approach is what fails (a more open hand
passes the object more often: on the demo's 32 grasps 11 executable against 5 with the half-closed pre-shape
alone); without, it only asks IK for the grasp and pre-grasp poses (seeded from the same start).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from afforddex_core.arm.arm_model import ArmModel
from afforddex_core.arm.collision import CollisionWorld, Table
from afforddex_core.arm.grasp_plan import GraspGoal, GraspPlanner, PlanError, PlanOptions, pregrasp_palm
from afforddex_core.arm.ik import GraspIk, IkResult


class _RememberingIk:
    """An IK that answers a pose it was asked before (from the same state) with the same result: the pre-shapes
    a grasp's check tries share every arm pose (the hand's joints do not move the arm), and a pose IK cannot reach
    costs every seed each time."""

    def __init__(self, ik: GraspIk) -> None:
        self.ik, self.arm = ik, ik.arm
        self._answers: dict[tuple[bytes, bytes], IkResult] = {}

    def forget(self) -> None:
        self._answers.clear()

    def solve(self, world_from_palm: np.ndarray, q_current: np.ndarray | None = None) -> IkResult:
        key = (np.asarray(world_from_palm, dtype=float).tobytes(),
               b"" if q_current is None else np.asarray(q_current, dtype=float).tobytes())
        if key not in self._answers:
            self._answers[key] = self.ik.solve(world_from_palm, q_current)
        return self._answers[key]


@dataclass(frozen=True)
class Verdict:
    note: str  # "" when the arm can execute the grasp, else why not
    pregrasp_q: np.ndarray  # (16,) the pre-shape it was checked with (for a failed grasp: the first tried)
    kind: str = ""  # the short reason, for a summary of many failures ("out of reach", "hit the table (lift)")


GraspCheck = Callable[[np.ndarray, np.ndarray], Verdict]  # (world_from_palm (4, 4), hand joints (16,)) -> verdict


@dataclass
class ArmReachability:
    arm: ArmModel = field(default_factory=ArmModel)
    approach_distance: float = 0.10  # m: the pre-grasp backs the palm off along its +z (as PlanOptions)
    ik: GraspIk | None = None
    motion: bool = True  # plan the whole motion against the table and the cloud, not only IK of two poses
    table: Table | None = field(default_factory=Table)  # as grasp_dispatch's (None: no table)
    # pre-shapes tried, each as a fraction of the way from the open hand (0) to the grasp joints (1)
    pregrasp_fractions: tuple[float, ...] = (0.5, 0.25, 0.0)

    def __post_init__(self) -> None:
        # a cheaper IK than the dispatcher's (8 seeds, 150 iterations) for the two poses alone: on the demo's 16
        # grasps the same verdicts in 0.53 s against 1.70 s; a grasp it wrongly misses is only ranked lower. The
        # motion check uses the dispatcher's, whose verdicts it repeats.
        self.ik = self.ik or (GraspIk(self.arm) if self.motion else GraspIk(self.arm, max_iterations=80, seeds=4))
        self._remembering = _RememberingIk(self.ik)
        self._planner = GraspPlanner(self.arm, self._remembering, PlanOptions(approach_distance=self.approach_distance))

    def __call__(self, world_from_palm: np.ndarray, arm_q: np.ndarray | None = None) -> bool:
        """True when IK reaches the pre-grasp pose from the arm joints `arm_q` (None: home) and the grasp pose
        from there."""
        palm = np.asarray(world_from_palm, dtype=float)
        pre = self.ik.solve(pregrasp_palm(palm, self.approach_distance), arm_q)
        return bool(pre.solved and self.ik.solve(palm, pre.q).solved)

    def scene(self, cloud: np.ndarray | None, arm_q: np.ndarray | None = None) -> GraspCheck:
        """The check of grasps in the scene of `cloud` (N, 3) world points, each motion planned from the arm
        joints `arm_q` (the arm's measured state; None: the home pose) with the hand open."""
        fractions = self.pregrasp_fractions
        if not fractions or not all(0.0 <= f <= 1.0 for f in fractions):
            raise ValueError(f"pregrasp_fractions must be values in [0, 1], got {fractions}")
        start = np.asarray(self.arm.home if arm_q is None else arm_q, dtype=float)
        if start.shape != (len(self.arm.arm),) or not np.all(np.isfinite(start)):
            raise ValueError(f"arm_q must be {len(self.arm.arm)} finite joint values, got {np.shape(arm_q)}")
        if not self.motion:
            def reach_only(world_from_palm: np.ndarray, hand_q: np.ndarray) -> Verdict:
                pre_shape = fractions[0] * np.asarray(hand_q, dtype=float)
                if self(world_from_palm, start):
                    return Verdict("", pre_shape)
                return Verdict("out of the arm's reach", pre_shape, "out of reach")

            return reach_only
        world = CollisionWorld(self.arm.description, self.table, cloud=cloud)
        open_hand = np.zeros(len(self.arm.hand))

        def check(world_from_palm: np.ndarray, hand_q: np.ndarray) -> Verdict:
            palm, grasp = np.asarray(world_from_palm, dtype=float), np.asarray(hand_q, dtype=float)
            self._remembering.forget()  # one grasp's poses at a time
            first: Verdict | None = None
            for f in fractions:
                try:
                    self._planner.plan(GraspGoal(palm, grasp, f * grasp), start, open_hand, world)
                    return Verdict("", f * grasp)
                except PlanError as err:
                    first = first or Verdict(str(err), f * grasp, err.kind)
                    if err.segment != "approach" or "collision" not in str(err):
                        break  # another pre-shape changes only the approach's sweep
            return first

        return check
