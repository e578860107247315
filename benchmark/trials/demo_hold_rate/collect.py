"""How often the demo's planned grasps lift the mug in the twin: PlanGrasp's planner on the demo's cloud (the
kept plan's 4096 points) with planner seeds, each executable grasp executed on a fresh twin (sim/execute.py).

    python benchmark/trials/demo_hold_rate/collect.py PLAN.npz 0,1,2 OUT.jsonl   # appends one line per grasp
"""

from __future__ import annotations

import dataclasses
import json
import sys

import numpy as np
import torch

from afforddex_core.arm.arm_model import ArmModel
from afforddex_core.arm.collision import Table
from afforddex_core.arm.grasp_plan import GraspGoal
from afforddex_core.arm.reachability import ArmReachability
from afforddex_core.planner import GraspPlanner, PlannerConfig
from afforddex_core.sim.execute import execute_grasp
from afforddex_core.sim.objects import SimObject
from afforddex_core.sim.twin import Twin
from afforddex_core.sim.twin_scene import TwinScene

DEMO_MUG = SimObject("mug", (0.04, 0.05))  # params/twin_demo.yaml


def main(plan: str, seeds: str, out_path: str) -> None:
    torch.set_num_threads(1)
    cloud = np.load(plan)["points"].astype(np.float32)
    arm = ArmModel()
    reach = ArmReachability(arm, 0.10, motion=True, table=Table(top_z=0.0))  # as params/planner.yaml
    base = PlannerConfig()
    with open(out_path, "a") as out:
        for seed in (int(s) for s in seeds.split(",")):
            cfg = dataclasses.replace(base, seed=seed, optimize=dataclasses.replace(base.optimize, table_z=0.0))
            result = GraspPlanner(config=cfg, reachability=reach).plan(
                cloud, command="pick up the mug by its handle", num_grasps=32)
            for rank, g in enumerate(result.grasps, 1):
                if g.reachable is False:
                    continue
                pose = np.eye(4)
                pose[:3, :3], pose[:3, 3] = g.grasp.rotation, g.grasp.translation
                run = execute_grasp(Twin(TwinScene(DEMO_MUG, arm)), GraspGoal(pose, g.grasp.joints, g.pregrasp_joints))
                out.write(json.dumps({
                    "seed": seed, "rank": rank, "score": g.score, "pen": g.max_penetration,
                    "contact": g.affordance_contact, "table": g.table_penetration, "rot": g.grasp.rotation.tolist(),
                    "t": g.grasp.translation.tolist(), "q": np.asarray(g.grasp.joints).tolist(),
                    "lifted": bool(run.lifted), "rise": run.min_rise}) + "\n")
                out.flush()
            print(f"seed {seed}: done", flush=True)


if __name__ == "__main__":
    main(*sys.argv[1:4])
