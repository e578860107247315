"""The fixture-crop trial's verdict (docs/models.md): the cropped arm (crop_maps.py, RUNS/crop_seed{0,1}_fold{1,2,3}.json)
against the gated arm of the same fold models (benchmark/trials/afm_fixture_gate_folds/scores_final_code.json).

Run from the repository root: `.venv/bin/python benchmark/trials/afm_fixture_crop_folds/verdict.py RUNS`.
"""
import json
import sys
from pathlib import Path

import numpy as np

runs = Path(sys.argv[1])
gated = json.loads(Path("benchmark/trials/afm_fixture_gate_folds/scores_final_code.json").read_text())
rows, crop_folds, gate_folds = {}, [], []
for f in "123":
    c = [json.loads((runs / f"crop_seed{s}_fold{f}.json").read_text())["cropped"] for s in "01"]
    g = [gated[f"fold{f}_seed{s}"]["gated"] for s in "01"]
    rows[f"fold{f}"] = {"cropped": c, "gated": g}
    crop_folds.append(float(np.mean(c)))
    gate_folds.append(float(np.mean(g)))
gain = bool(np.mean(crop_folds) >= np.mean(gate_folds) + 0.01
            and all(c >= g for c, g in zip(crop_folds, gate_folds, strict=True)))
for arm, folds in (("gated", gate_folds), ("cropped", crop_folds)):
    print(f"{arm}: " + " / ".join(f"{v:.4f}" for v in folds) + f"; mean {np.mean(folds):.4f}")
print("gain by the rule:", gain)
print(json.dumps({"folds": rows, "gated": gate_folds, "cropped": crop_folds, "gain": gain}, indent=1))
