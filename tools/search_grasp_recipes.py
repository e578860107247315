"""Random search for LEAP grasp recipes (palm offset + closing target) that hold primitives in
MuJoCo; prints the recipes that pass the hold test for the most objects (JSON lines).

    .venv/bin/python tools/search_grasp_recipes.py --candidates 200 --out recipes.jsonl
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp

import numpy as np

from afforddex_core.sim import grasps as G
from afforddex_core.sim.objects import SimObject

OBJECTS = [SimObject("cylinder", (0.04, 0.07)), SimObject("cylinder", (0.035, 0.065)),
           SimObject("box", (0.035, 0.035, 0.07)), SimObject("mug", (0.04, 0.07))]
LOW = np.array([0.0, 0.6, 0.4, 0.3] * 3 + [0.8, 0.0, 0.0, 0.0])
HIGH = np.array([0.0, 1.4, 1.4, 1.2] * 3 + [1.9, 1.6, 1.2, 1.2])


def _recipe(seed: int) -> dict:
    rng = np.random.default_rng(seed)
    return {"kind": str(rng.choice(["side_left", "side_right", "top"])),
            "offset": [float(rng.uniform(-0.02, 0.05)), float(rng.uniform(-0.06, 0.0)), float(rng.uniform(0.0, 0.03))],
            "target": [float(v) for v in rng.uniform(LOW, HIGH)]}


def pose_for(obj: SimObject, recipe: dict) -> np.ndarray:
    radius = obj.size[0] if obj.kind != "box" else float(np.hypot(obj.size[0], obj.size[1])) * 0.8
    x, y, dz = recipe["offset"]
    depth = -(abs(G.PALMAR_FACE_Z) + radius + dz)
    if recipe["kind"] == "top":
        return G.top_grasp_pose(obj, (x, y, depth))
    return G.side_grasp_pose(obj, (x, y, depth), 0.0, recipe["kind"] == "side_left")


def evaluate(seed: int) -> dict:
    recipe = _recipe(seed)
    target = np.asarray(recipe["target"])
    rises = []
    for obj in OBJECTS:
        palm = pose_for(obj, recipe)
        q = G.contact_joints(obj, palm, target)
        rises.append(round(G.hold_test(obj, palm, q).min_rise, 4))
    return {"seed": seed, **recipe, "rises": rises, "held": int(sum(r >= G.MIN_RISE for r in rises))}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--candidates", type=int, default=200)
    ap.add_argument("--start", type=int, default=0)
    ap.add_argument("--out", default="recipes.jsonl")
    args = ap.parse_args()
    with mp.Pool(2) as pool, open(args.out, "a") as out:
        for k, result in enumerate(pool.imap_unordered(evaluate, range(args.start, args.start + args.candidates))):
            out.write(json.dumps(result) + "\n")
            out.flush()
            if result["held"] >= 2:
                print(f"[{k + 1}/{args.candidates}] seed {result['seed']}: held {result['held']}/4 {result['rises']}",
                      flush=True)


if __name__ == "__main__":
    main()
