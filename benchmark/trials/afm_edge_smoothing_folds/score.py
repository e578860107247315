"""Score the edge-aware smoothing grid on the cached fold maps (cache_maps.py; the rule in docs/models.md)."""
import itertools
import json
import pickle
from pathlib import Path

import numpy as np
import torch
from scipy.spatial import cKDTree

from afforddex_core.affordance.metrics import IOU_THRESHOLD, point_iou

KS, RS, PS = (16, 32, 64), (1, 2, 4), (0, 4, 16, 64)
LEVELS = tuple(round(0.2 + 0.05 * i, 2) for i in range(11))


def fold_scores(scenes):
    ious = {key: [] for key in itertools.product(KS, RS, PS, LEVELS)}
    for s in scenes:
        pts, nrm, raw, truth = s["points"], s["normals"], s["raw"], torch.from_numpy(s["truth"])
        near = cKDTree(pts).query(pts, k=max(KS))[1]
        for k in KS:
            idx = near[:, :k]
            cos = np.abs(np.einsum("nd,nkd->nk", nrm, nrm[idx]))
            for p in PS:
                w = cos ** p if p else np.ones_like(cos)
                w = w / w.sum(-1, keepdims=True)
                a = raw
                for r in range(1, max(RS) + 1):
                    a = (a[:, idx] * w[None]).sum(-1)
                    if r in RS:
                        t = torch.from_numpy(a.astype(np.float32))
                        for lv in LEVELS:
                            ious[(k, r, p, lv)] += point_iou((t >= lv).float(), truth, IOU_THRESHOLD).tolist()
    return {key: float(np.mean(v)) for key, v in ious.items()}, sum(len(s["raw"]) for s in scenes)


folds = {}
for f in ("1", "2", "3"):
    folds[f], n = fold_scores(pickle.loads(Path(f"runs/edge/fold{f}.pkl").read_bytes()))
    print("fold", f, n, "maps; check shipped (32,1,0,0.3):", round(folds[f][(32, 1, 0, 0.3)], 4), flush=True)
mean = {key: np.mean([folds[f][key] for f in folds]) for key in folds["1"]}
rows = sorted(mean, key=lambda k: -mean[k])
base = next(k for k in rows if k[2] == 0)
cand = next(k for k in rows if k[2] > 0)
for name, key in (("baseline", base), ("candidate", cand), ("shipped", (32, 1, 0, 0.3))):
    print(name, "k,R,p,level", key, "folds", [round(folds[f][key], 4) for f in folds], "mean", round(mean[key], 4))
print("top 15:")
for key in rows[:15]:
    print(key, [round(folds[f][key], 4) for f in folds], round(mean[key], 4))
gain = mean[cand] >= mean[base] + 0.01 and all(folds[f][cand] > folds[f][base] for f in folds)
print("GAIN" if gain else "NO GAIN", round(mean[cand] - mean[base], 4))
Path("runs/edge/scores.json").write_text(json.dumps(
    {"rows": [dict(k=k[0], rounds=k[1], power=k[2], level=k[3], folds=[folds[f][k] for f in folds], mean=float(mean[k])) for k in rows],
     "baseline": base, "candidate": cand, "gain": bool(gain)}, indent=1))
