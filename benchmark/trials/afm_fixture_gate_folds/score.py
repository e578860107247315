"""The known-fixture gate's fold figures (docs/models.md, "Known fixtures"): the cached fold maps of both seeds at
the shipped settings (32 neighbours, level 0.3), without and with the gate (affordance/fixtures/), and per category.

Run from the repository root: `.venv/bin/python benchmark/trials/afm_fixture_gate_folds/score.py CACHE_DIR`
(CACHE_DIR/seed{0,1}_fold{1,2,3}.pkl from benchmark/trials/afm_support_gate_folds/cache_maps.py).
"""
import json
import pickle
import sys
from pathlib import Path

import numpy as np
import torch
from scipy.spatial import cKDTree

from afforddex_core.affordance.fixtures import FixtureGate
from afforddex_core.affordance.metrics import point_iou

NEIGHBOURS, LEVEL = 32, 0.3
cache = Path(sys.argv[1])
gate = FixtureGate()
result: dict = {}
for fold in "123":
    masks = None
    for seed in "01":
        scenes = pickle.loads((cache / f"seed{seed}_fold{fold}.pkl").read_bytes())
        if masks is None:  # the gate depends on the cloud only: the same for both seeds' maps
            masks = [torch.from_numpy(gate.cloud_mask(s["points"], s["normals"])) for s in scenes]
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
    folds = [float(np.mean([result[f"fold{f}_seed{s}"][arm] for s in "01"])) for f in "123"]
    result[arm] = {"folds": folds, "mean": float(np.mean(folds))}
    print(f"{arm}: " + " / ".join(f"fold {f} {result[f'fold{f}_seed0'][arm]:.4f}, {result[f'fold{f}_seed1'][arm]:.4f}"
                                  f" (mean {v:.4f})" for f, v in zip("123", folds, strict=True))
          + f"; three-fold mean {np.mean(folds):.4f}")
gated = result["gated"]
result["gain"] = bool(gated["mean"] >= 0.3126 and all(g >= u for g, u in zip(gated["folds"], result["ungated"]["folds"], strict=True)))
print("gain by the rule:", result["gain"])
print(json.dumps(result, indent=1))
