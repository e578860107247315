"""The cropped-cloud arm of the fixture-crop trial (docs/models.md, "The AFM on the cloud without its fixtures"): a
fold model's maps of its held-out scenes when the AFM reads only the points the known-fixture gate keeps, at the
shipped settings (temperature 1, 10 steps, 32 neighbours within the kept points, level 0.3), 0 on the gated points.

Run from the repository root: `OMP_NUM_THREADS=1 .venv/bin/python benchmark/trials/afm_fixture_crop_folds/crop_maps.py
FOLD MODEL OUT.json`.
"""
import json
import sys
from pathlib import Path

import numpy as np
import torch
from scipy.spatial import cKDTree
from tqdm import tqdm

from afforddex_core.affordance.fixtures import FixtureGate
from afforddex_core.affordance.metrics import point_iou
from afforddex_core.eval.afm_tuning import scene_inputs
from afforddex_core.eval.model_eval import eval_scenes
from afforddex_core.model_files import load_model

NEIGHBOURS, LEVEL, TEMPERATURE, STEPS = 32, 0.3, 1.0, 10
fold, model, out = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])
split = {"1": "open_set_a_dev", "2": "open_set_a_dev2", "3": "open_set_a_dev3"}[fold]
torch.set_num_threads(1)
afm, _ = load_model(model)
gate = FixtureGate()
scenes = eval_scenes("dataset/scenes", split, "unseen", 1)
inputs = scene_inputs(afm, Path("dataset/scenes"), scenes)
gen = torch.Generator().manual_seed(0)
ious: list[float] = []
for s in tqdm(inputs, desc=f"fold {fold} cropped maps"):
    points, normals = s.points[0].numpy(), s.normals[0].numpy()
    keep = ~gate.cloud_mask(points, normals)
    kept = torch.from_numpy(points[keep])[None]
    kept_normals = torch.from_numpy(normals[keep])[None]
    near = torch.from_numpy(cKDTree(points[keep]).query(points[keep], k=min(NEIGHBOURS, int(keep.sum())))[1])
    hits = torch.zeros(len(s.text), len(points))
    for g, (text, direction) in enumerate(zip(s.text, s.direction, strict=True)):
        raw = afm.predict(kept, text, direction, STEPS, gen, TEMPERATURE, kept_normals, calibrated=False)[0]
        hits[g, torch.from_numpy(np.flatnonzero(keep))] = (raw[near].mean(-1) >= LEVEL).float()
    ious += point_iou(hits, s.truth).tolist()
out.parent.mkdir(parents=True, exist_ok=True)
out.write_text(json.dumps({"fold": fold, "model": str(model), "maps": len(ious), "cropped": float(np.mean(ious))}))
print(fold, model, len(ious), f"{np.mean(ious):.4f}")
