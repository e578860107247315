"""Cache a fold model's raw maps (temperature 1, 10 steps, seed 0: tune-afm's) and the estimated cloud normals.

Run from the repository root: `OMP_NUM_THREADS=1 .venv/bin/python benchmark/trials/afm_support_gate_folds/cache_maps.py
FOLD MODEL OUT.pkl` (the nineteenth session's runs/edge/foldN.pkl are this for the seed-0 fold models).
"""
import pickle
import sys
from pathlib import Path

import torch

from afforddex_core.eval.afm_tuning import raw_maps, scene_inputs
from afforddex_core.eval.model_eval import eval_scenes
from afforddex_core.model_files import load_model

fold, model, out = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])
split = {"1": "open_set_a_dev", "2": "open_set_a_dev2", "3": "open_set_a_dev3"}[fold]
torch.set_num_threads(1)
afm, _ = load_model(model)
scenes = eval_scenes("dataset/scenes", split, "unseen", 1)
inputs = scene_inputs(afm, Path("dataset/scenes"), scenes)
maps = raw_maps(afm, inputs, 1.0, 10, 0)
rows = [dict(points=m.points, normals=i.normals[0].numpy(), raw=m.raw.numpy(), truth=m.truth.numpy())
        for m, i in zip(maps, inputs, strict=True)]
out.parent.mkdir(parents=True, exist_ok=True)
out.write_bytes(pickle.dumps(rows))
print("done", fold, len(rows), sum(len(r["raw"]) for r in rows))
