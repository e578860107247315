"""Lift benchmark on the twin: constructed grasps of primitives, executed with the arm."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from afforddex_core.arm.grasp_plan import PlanError
from afforddex_core.sim.execute import execute_grasp
from afforddex_core.sim.grasps import construct_grasp
from afforddex_core.sim.objects import SimObject
from afforddex_core.sim.twin import Twin
from afforddex_core.sim.twin_scene import TwinScene


@dataclass
class LiftReport:
    objects: int = 0
    constructed: int = 0  # grasps that held in the static test
    executed: int = 0
    lifted: int = 0
    plan_failures: list[str] = field(default_factory=list)
    rises: list[float] = field(default_factory=list)
    real_time_factors: list[float] = field(default_factory=list)
    by_kind: dict[str, list[int]] = field(default_factory=dict)  # kind -> [executed, lifted]

    @property
    def lift_rate(self) -> float:
        return self.lifted / self.executed if self.executed else float("nan")


def random_objects(count: int, seed: int = 0) -> list[SimObject]:
    """Boxes, cylinders and mugs of graspable sizes, jittered on the table in front of the robot."""
    rng = np.random.default_rng(seed)
    kinds = ["cylinder", "box", "mug"]
    out = []
    for i in range(count):
        kind = kinds[i % 3]
        half_h = float(rng.uniform(0.075, 0.085))
        xy = (float(rng.uniform(-0.03, 0.03)), float(rng.uniform(-0.03, 0.03)))
        if kind == "box":
            size = (float(rng.uniform(0.03, 0.037)), float(rng.uniform(0.03, 0.04)), half_h)
        else:
            size = (float(rng.uniform(0.038, 0.045)), half_h)
        out.append(SimObject(kind, size, xy, mass=float(rng.uniform(0.1, 0.2))))
    return out


def run(count: int = 30, seed: int = 0, progress: Callable[[str], None] | None = None) -> LiftReport:
    report = LiftReport()
    for obj in random_objects(count, seed):
        report.objects += 1
        found = construct_grasp(obj)
        if found is None:
            if progress:
                progress(f"{obj.kind} {np.round(obj.size, 3)}: no grasp held in the static test")
            continue
        report.constructed += 1
        grasp, _ = found
        twin = Twin(TwinScene(obj))
        try:
            result = execute_grasp(twin, grasp.goal)
        except PlanError as err:
            report.plan_failures.append(str(err))
            continue
        report.executed += 1
        report.lifted += result.lifted
        report.rises.append(result.min_rise)
        report.real_time_factors.append(result.real_time_factor)
        counts = report.by_kind.setdefault(obj.kind, [0, 0])
        counts[0] += 1
        counts[1] += result.lifted
        if progress:
            progress(f"{obj.kind} {np.round(obj.size, 3)}: {'lifted' if result.lifted else 'not lifted'} "
                     f"(lowest rise {100 * result.min_rise:.1f} cm over the 2 s hold, real time x{result.real_time_factor:.1f})")
    return report
