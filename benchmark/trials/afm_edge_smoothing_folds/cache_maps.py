"""Cache one fold model's raw maps (temperature 1, seed 0, 10 steps: tune-afm's) and the cloud normals in
runs/edge/foldN.pkl. Run from the repository root: `OMP_NUM_THREADS=1 .venv/bin/python benchmark/trials/afm_edge_smoothing_folds/cache_maps.py N`."""
import pickle
import sys
from pathlib import Path

import torch

from afforddex_core.eval.afm_tuning import raw_maps, scene_inputs
from afforddex_core.eval.model_eval import eval_scenes
from afforddex_core.model_files import load_model

fold = sys.argv[1]
split = {"1": "open_set_a_dev", "2": "open_set_a_dev2", "3": "open_set_a_dev3"}[fold]
torch.set_num_threads(1)
afm, _ = load_model(Path(f"benchmark/trials/afm_mean_map_folds/afm_fold{fold}.pt"))
scenes = eval_scenes("dataset/scenes", split, "unseen", 1)
inputs = scene_inputs(afm, Path("dataset/scenes"), scenes)
maps = raw_maps(afm, inputs, 1.0, 10, 0)
out = [dict(points=m.points, normals=i.normals[0].numpy(), raw=m.raw.numpy(), truth=m.truth.numpy())
       for m, i in zip(maps, inputs, strict=True)]
Path(f"runs/edge/fold{fold}.pkl").write_bytes(pickle.dumps(out))
print("done", fold, len(out), sum(len(o["raw"]) for o in out))
