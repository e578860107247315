"""The planner benchmark: PlanGrasp's work (intention, AFM, GFM, optimisation, ranking) timed per stage."""

from __future__ import annotations

import time
from collections.abc import Iterator

import numpy as np
import torch

from afforddex_core.arm.arm_model import DEFAULT_BASE_XYZ_RPY, ArmModel
from afforddex_core.arm.reachability import ArmReachability
from afforddex_core.data.objects.catalog import sample_object
from afforddex_core.geometry.rotations import xyz_rpy_to_matrix
from afforddex_core.planner import GraspPlanner

MUG_X = 0.5  # m: where the benchmarks' mug stands along x

COMMANDS = ("use the mug by its handle", "hold the mug from above", "hand over the mug",
            "lift the mug from the left by its body")


def mug_cloud(points: int, index: int) -> np.ndarray:
    """A mug of the catalogue standing on z = 0, 0.5 m in front of the origin: the benchmarks' scene."""
    pts, _, _ = sample_object("mug", index, seed=0).surface(points, seed=index)
    return (pts - np.array([0.0, 0.0, pts[:, 2].min()]) + np.array([MUG_X, 0.0, 0.0])).astype(np.float32)


def arm_behind_the_mug() -> ArmReachability:
    """The execution check of an arm whose base stands 55 cm behind the benchmark's mug, as in the demo."""
    base = np.array(DEFAULT_BASE_XYZ_RPY, dtype=float)
    base[0] += MUG_X
    return ArmReachability(ArmModel(base=xyz_rpy_to_matrix(base)))


def run(planner: GraspPlanner, calls: int, grasps: int, points: int) -> Iterator[str]:
    clouds = [mug_cloud(points, i) for i in range(4)]
    start = time.perf_counter()
    planner.plan(clouds[0], command=COMMANDS[0], num_grasps=grasps)  # warm-up: caches, lazy imports, compiling
    warm_up = time.perf_counter() - start
    rows: list[dict[str, float]] = []
    grasp_verdicts = []
    for i in range(calls):
        start = time.perf_counter()
        result = planner.plan(clouds[i % 4], command=COMMANDS[i % len(COMMANDS)], num_grasps=grasps)
        total = time.perf_counter() - start
        rows.append({**result.timings, "total": total})
        grasp_verdicts.append(result.grasps)
    stages = list(rows[0])
    yield (f"PlanGrasp work: {grasps} grasps, {points}-point cloud, AFM {planner.config.afm_steps} steps, "
           f"GFM {planner.config.gfm_steps} steps, {planner.config.optimize.iterations} optimisation iterations; "
           f"{calls} calls on {torch.get_num_threads()} CPU threads"
           + (f" ({torch.cuda.get_device_name()})" if planner.device.type == "cuda" else "")
           + ("; GFM and optimisation compiled" if planner.config.compiled else ""))
    if planner.reachability is not None:
        executable = [sum(g.reachable is True for g in r) for r in grasp_verdicts]
        yield (f"execution check in the ranking: {np.median(executable):.0f} of {grasps} grasps executable "
               f"(median over the calls)")
    yield f"warm-up call (not counted): {warm_up:.1f} s"
    yield f"{'stage':<10} {'median s':>9} {'p90 s':>9}"
    for s in stages:
        v = np.array([r.get(s, 0.0) for r in rows])
        yield f"{s:<10} {np.median(v):9.3f} {np.percentile(v, 90):9.3f}"
