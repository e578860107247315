"""A fold model's maps at the shipped settings given the dataset's mesh normals instead of the estimated ones (paired:
the same weights and noise). Run from the repository root: `OMP_NUM_THREADS=1 .venv/bin/python
benchmark/trials/afm_estimated_normals_folds/mesh_normals_look.py FOLD MODEL OUT.json`."""
import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import torch

from afforddex_core.data.datasets import load_scene
from afforddex_core.eval.afm_tuning import raw_maps, scene_inputs, score_grid
from afforddex_core.eval.model_eval import eval_scenes
from afforddex_core.model_files import load_model

fold, model, out = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])
split = {"1": "open_set_a_dev", "2": "open_set_a_dev2", "3": "open_set_a_dev3"}[fold]
torch.set_num_threads(1)
afm, _ = load_model(model)
scenes = eval_scenes("dataset/scenes", split, "unseen", 1)
inputs = scene_inputs(afm, Path("dataset/scenes"), scenes)
res = {}
est = score_grid(raw_maps(afm, inputs, 1.0, 10, 0), (0.3,), (32,))[(32, 0.3)]
mesh_inputs = [replace(i, normals=torch.from_numpy(load_scene(f"dataset/scenes/scenes/{s['scene']}.npz")["normals"])[None])
               for s, i in zip(scenes, inputs, strict=True)]
cos = np.mean([float((i.normals[0] * m.normals[0]).sum(-1).abs().median()) for i, m in zip(inputs, mesh_inputs, strict=False)])
mesh = score_grid(raw_maps(afm, mesh_inputs, 1.0, 10, 0), (0.3,), (32,))[(32, 0.3)]
out.write_text(json.dumps(dict(fold=fold, model=str(model), estimated=est, mesh=mesh, median_abs_cos=cos)))
print(fold, model, f"estimated {est:.4f} mesh {mesh:.4f} diff {mesh-est:+.4f} median|cos| {cos:.3f}")
