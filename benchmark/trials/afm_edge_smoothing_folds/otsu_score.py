"""Each map's own Otsu level on the cached fold maps (cache_maps.py), after smoothing over 0/16/32/64 points.

Run from the repository root: `.venv/bin/python benchmark/trials/afm_edge_smoothing_folds/otsu_score.py [BINS]`.
"""

import pickle
import sys
from pathlib import Path

import numpy as np
import torch
from scipy.spatial import cKDTree

from afforddex_core.affordance.calibration import otsu_levels
from afforddex_core.affordance.metrics import point_iou

BINS = int(sys.argv[1]) if len(sys.argv) > 1 else 64
NEIGHBOURS = (0, 16, 32, 64)

scores: dict[str, dict[int, float]] = {}
for fold in "123":
    ious: dict[int, list[float]] = {k: [] for k in NEIGHBOURS}
    for s in pickle.loads(Path(f"runs/edge/fold{fold}.pkl").read_bytes()):
        near = torch.from_numpy(cKDTree(s["points"]).query(s["points"], k=max(NEIGHBOURS))[1])
        raw, truth = torch.from_numpy(s["raw"]), torch.from_numpy(s["truth"])
        for k in NEIGHBOURS:
            maps = raw if k <= 1 else raw[:, near[:, :k]].mean(-1)
            ious[k] += point_iou((maps >= otsu_levels(maps, 0.3, BINS)).float(), truth).tolist()
    scores[fold] = {k: float(np.mean(v)) for k, v in ious.items()}
for k in NEIGHBOURS:
    per_fold = [scores[f][k] for f in "123"]
    print(f"bins {BINS}, {k} neighbours: folds {' / '.join(f'{v:.4f}' for v in per_fold)}, mean {np.mean(per_fold):.4f}")
