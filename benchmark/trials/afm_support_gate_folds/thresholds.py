"""The support gate's level trial (docs/models.md): score.py's paired fold score at several support-probability
thresholds, each fold's probabilities computed once.

Run from the repository root: `.venv/bin/python benchmark/trials/afm_support_gate_folds/thresholds.py CACHE_DIR
SEG_DIR` (as score.py).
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
THRESHOLDS = (0.3, 0.5, 0.7, 0.9)
SPLITS = {"1": "open_set_a_dev", "2": "open_set_a_dev2", "3": "open_set_a_dev3"}
cache, segs = Path(sys.argv[1]), Path(sys.argv[2])
torch.set_num_threads(2)
scores: dict[str, dict[str, list[float]]] = {}  # arm -> fold -> per-seed means
for fold, split in SPLITS.items():
    seg, _ = load_model(segs / split / "model.pt")
    probability = None
    for seed in "01":
        scenes = pickle.loads((cache / f"seed{seed}_fold{fold}.pkl").read_bytes())
        if probability is None:  # the cloud's alone: the same for both seeds' maps
            probability = [seg.probability(torch.from_numpy(s["points"])[None],
                                           torch.from_numpy(s["normals"])[None])[0] for s in scenes]
        ious: dict[str, list[float]] = {"ungated": [], **{f"{t:g}": [] for t in THRESHOLDS}}
        for s, p in zip(scenes, probability, strict=True):
            near = torch.from_numpy(cKDTree(s["points"]).query(s["points"], k=NEIGHBOURS)[1])
            hit = (torch.from_numpy(s["raw"])[:, near].mean(-1) >= LEVEL).float()
            truth = torch.from_numpy(s["truth"])
            ious["ungated"] += point_iou(hit, truth).tolist()
            for t in THRESHOLDS:
                mask = p > t
                mask = mask & ~mask.all()  # never the whole cloud (SupportSegmenter.support_mask)
                ious[f"{t:g}"] += point_iou(hit.masked_fill(mask, 0.0), truth).tolist()
        for arm, values in ious.items():
            scores.setdefault(arm, {}).setdefault(fold, []).append(float(np.mean(values)))
result = {}
for arm, folds in scores.items():
    means = [float(np.mean(folds[f])) for f in SPLITS]
    result[arm] = {"seeds": {f: folds[f] for f in SPLITS}, "folds": means, "mean": float(np.mean(means))}
base = result["ungated"]["folds"]
kept = [a for a in result if a != "ungated" and all(v >= b for v, b in zip(result[a]["folds"], base, strict=True))]
best = max(kept, key=lambda a: result[a]["mean"]) if kept else None
print("| arm | fold 1 (seed 0, 1: mean) | fold 2 | fold 3 | mean |")
print("|---|---|---|---|---|")
for arm, r in result.items():
    cells = " | ".join(f"{r['seeds'][f][0]:.4f}, {r['seeds'][f][1]:.4f}: {m:.4f}" for f, m in
                      zip(SPLITS, r["folds"], strict=True))
    print(f"| {'ungated' if arm == 'ungated' else 'threshold ' + arm} | {cells} | {r['mean']:.4f} |")
gain = best is not None and result[best]["mean"] >= result["ungated"]["mean"] + 0.01
print(f"no fold lower at: {kept}; chosen: {best}; gain by the rule: {gain}")
print(json.dumps({"arms": result, "no_fold_lower": kept, "chosen": best, "gain": gain}, indent=1))
