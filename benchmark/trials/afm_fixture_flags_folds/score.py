"""The fixture-flag trial's verdict (docs/models.md, "The gate's flag as a point feature"): each fold model's cached raw
maps (score_folds.sh) at the shipped settings (32 neighbours, level 0.3), in two arms: "flags, gated" (the map then set
to 0 on the flagged points, as the shipped gate does) and "flags" (not set to 0: the AFM alone decides there), against
the gated arm of the baseline fold models (benchmark/trials/afm_fixture_gate_folds/scores_final_code.json).

An arm gains if its three-fold mean (each fold the mean of seeds 0 and 1) is at least the baseline's + 0.01 and no
fold's mean is below the baseline's; if both gain, the higher three-fold mean is chosen. Only a chosen arm's A model
is looked at (a_stage.sh).

Run from the repository root: `.venv/bin/python benchmark/trials/afm_fixture_flags_folds/score.py RUNS`.
"""
import json
import pickle
import sys
from pathlib import Path

import numpy as np
import torch
from scipy.spatial import cKDTree

from afforddex_core.affordance.metrics import point_iou

NEIGHBOURS, LEVEL = 32, 0.3
runs = Path(sys.argv[1])
baseline = json.loads(Path("benchmark/trials/afm_fixture_gate_folds/scores_final_code.json").read_text())
result: dict = {}
for fold in "123":
    for seed in "01":
        scenes = pickle.loads((runs / f"seed{seed}_fold{fold}.pkl").read_bytes())
        arms: dict[str, list[float]] = {"flags_gated": [], "flags": []}
        flagged = []
        for s in scenes:
            flag = torch.from_numpy(s["normals"][:, 3] > 0.5)  # the default gate's flags, as the AFM read them
            near = torch.from_numpy(cKDTree(s["points"]).query(s["points"], k=NEIGHBOURS)[1])
            hit = (torch.from_numpy(s["raw"])[:, near].mean(-1) >= LEVEL).float()
            truth = torch.from_numpy(s["truth"])
            arms["flags"] += point_iou(hit, truth).tolist()
            arms["flags_gated"] += point_iou(hit.masked_fill(flag, 0.0), truth).tolist()
            flagged.append(float(flag.float().mean()))
        result[f"fold{fold}_seed{seed}"] = {"maps": len(arms["flags"]), "flagged_points": float(np.mean(flagged)),
                                            **{arm: float(np.mean(v)) for arm, v in arms.items()}}
base = [float(np.mean([baseline[f"fold{f}_seed{s}"]["gated"] for s in "01"])) for f in "123"]
result["baseline_gated"] = {"folds": base, "mean": float(np.mean(base))}
print("baseline (gated): " + " / ".join(f"{v:.4f}" for v in base) + f"; mean {np.mean(base):.4f}")
for arm in ("flags_gated", "flags"):
    folds = [float(np.mean([result[f"fold{f}_seed{s}"][arm] for s in "01"])) for f in "123"]
    gain = bool(np.mean(folds) >= np.mean(base) + 0.01 and all(a >= b for a, b in zip(folds, base, strict=True)))
    result[arm] = {"folds": folds, "mean": float(np.mean(folds)), "gain": gain}
    print(f"{arm}: " + " / ".join(f"fold {f} {result[f'fold{f}_seed0'][arm]:.4f}, {result[f'fold{f}_seed1'][arm]:.4f}"
                                  f" (mean {v:.4f})" for f, v in zip("123", folds, strict=True))
          + f"; three-fold mean {np.mean(folds):.4f}; gain by the rule: {gain}")
gaining = [arm for arm in ("flags_gated", "flags") if result[arm]["gain"]]
result["chosen"] = max(gaining, key=lambda arm: result[arm]["mean"]) if gaining else None
print("chosen arm:", result["chosen"])
out = runs / "verdict.json"
out.write_text(json.dumps(result, indent=1))
print("written", out)
