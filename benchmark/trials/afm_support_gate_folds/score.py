"""The support gating trial's figures (docs/models.md): the cached fold maps (cache_maps.py) of both seeds at the
shipped settings (32 neighbours, level 0.3), without and with the fold's support segmenter's gate.

Run from the repository root: `.venv/bin/python benchmark/trials/afm_support_gate_folds/score.py CACHE_DIR SEG_DIR`
(CACHE_DIR/seed{0,1}_fold{1,2,3}.pkl; SEG_DIR/open_set_a_dev{,2,3}/model.pt).
"""
import json
import pickle
import sys
from pathlib import Path

import numpy as np
import torch
from scipy.spatial import cKDTree

from afforddex_core.affordance.metrics import point_iou
from afforddex_core.model_files import load_model

NEIGHBOURS, LEVEL = 32, 0.3
SPLITS = {"1": "open_set_a_dev", "2": "open_set_a_dev2", "3": "open_set_a_dev3"}
cache, segs = Path(sys.argv[1]), Path(sys.argv[2])
torch.set_num_threads(2)
result: dict = {}
for fold, split in SPLITS.items():
    seg, _ = load_model(segs / split / "model.pt")
    masks = None
    for seed in "01":
        scenes = pickle.loads((cache / f"seed{seed}_fold{fold}.pkl").read_bytes())
        if masks is None:  # the gate depends on the cloud only: the same for both seeds' maps
            masks = [seg.support_mask(torch.from_numpy(s["points"])[None], torch.from_numpy(s["normals"])[None])[0]
                     for s in scenes]
        plain, gated = [], []
        for s, mask in zip(scenes, masks, strict=True):
            near = torch.from_numpy(cKDTree(s["points"]).query(s["points"], k=NEIGHBOURS)[1])
            hit = (torch.from_numpy(s["raw"])[:, near].mean(-1) >= LEVEL).float()
            truth = torch.from_numpy(s["truth"])
            plain += point_iou(hit, truth).tolist()
            gated += point_iou(hit.masked_fill(mask, 0.0), truth).tolist()
        result[f"fold{fold}_seed{seed}"] = {"maps": len(plain), "ungated": float(np.mean(plain)),
                                            "gated": float(np.mean(gated))}
    result[f"fold{fold}_gated_points"] = float(np.mean([m.float().mean().item() for m in masks]))
for arm in ("ungated", "gated"):
    folds = [np.mean([result[f"fold{f}_seed{s}"][arm] for s in "01"]) for f in SPLITS]
    result[arm] = {"folds": [float(v) for v in folds], "mean": float(np.mean(folds))}
    print(f"{arm}: " + " / ".join(f"fold {f} {result[f'fold{f}_seed0'][arm]:.4f}, {result[f'fold{f}_seed1'][arm]:.4f}"
                                  f" (mean {v:.4f})" for f, v in zip(SPLITS, folds, strict=False)) + f"; three-fold mean {np.mean(folds):.4f}")
print(json.dumps(result, indent=1))
