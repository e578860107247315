"""The support gating trial, looked at afterwards (folds only): per held-out category of each fold, seed 0's maps at
the shipped settings ungated, gated by the fold's segmenter and gated by the dataset's labels (the oracle), with
how much of the shelf the segmenter gates and how much of the object it gates wrongly.

Run from the repository root: `.venv/bin/python benchmark/trials/afm_support_gate_folds/per_category.py CACHE_DIR
SEG_DIR` (as score.py; the rows of CACHE_DIR/seed0_foldN.pkl follow eval_scenes' order).
"""
import pickle
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import torch
from scipy.spatial import cKDTree

from afforddex_core.affordance.metrics import point_iou
from afforddex_core.data.datasets import load_scene
from afforddex_core.eval.model_eval import eval_scenes
from afforddex_core.model_files import load_model

NEIGHBOURS, LEVEL = 32, 0.3
SPLITS = {"1": "open_set_a_dev", "2": "open_set_a_dev2", "3": "open_set_a_dev3"}
cache, segs = Path(sys.argv[1]), Path(sys.argv[2])
torch.set_num_threads(2)
print("| fold | category | maps | ungated | gated | oracle gate | shelf share of cloud | shelf gated | object gated |")
print("|---|---|---|---|---|---|---|---|---|")
for fold, split in SPLITS.items():
    seg, _ = load_model(segs / split / "model.pt")
    rows = pickle.loads((cache / f"seed0_fold{fold}.pkl").read_bytes())
    scenes = eval_scenes("dataset/scenes", split, "unseen", 1)
    stats: dict[str, dict[str, list]] = defaultdict(lambda: defaultdict(list))
    for s, row in zip(scenes, rows, strict=True):
        shelf = torch.from_numpy(load_scene(f"dataset/scenes/scenes/{s['scene']}.npz")["object_label"] == 1)
        mask = seg.support_mask(torch.from_numpy(row["points"])[None], torch.from_numpy(row["normals"])[None])[0]
        near = torch.from_numpy(cKDTree(row["points"]).query(row["points"], k=NEIGHBOURS)[1])
        hit = (torch.from_numpy(row["raw"])[:, near].mean(-1) >= LEVEL).float()
        truth = torch.from_numpy(row["truth"])
        c = stats[s["category"]]
        c["ungated"] += point_iou(hit, truth).tolist()
        c["gated"] += point_iou(hit.masked_fill(mask, 0.0), truth).tolist()
        c["oracle"] += point_iou(hit.masked_fill(shelf, 0.0), truth).tolist()
        c["shelf"].append(shelf.float().mean().item())
        if shelf.any():
            c["shelf_gated"].append(mask[shelf].float().mean().item())
        c["object_gated"].append(mask[~shelf].float().mean().item())
    for name, c in sorted(stats.items()):
        shelf_gated = f"{np.mean(c['shelf_gated']):.2f}" if c["shelf_gated"] else "-"
        print(f"| {fold} | {name} | {len(c['ungated'])} | {np.mean(c['ungated']):.4f} | {np.mean(c['gated']):.4f} | "
              f"{np.mean(c['oracle']):.4f} | {np.mean(c['shelf']):.2f} | {shelf_gated} | "
              f"{np.mean(c['object_gated']):.2f} |")
