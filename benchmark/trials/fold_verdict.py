"""A two-seed fold trial's verdict by the rule of the trials since 2026-12-24 (docs/models.md): each fold model's
Point IoU at the shipped settings (temperature 1, 32 neighbours, level 0.3) against the baseline fold model of the
same seed and fold; a gain if the six differences average at least 0.01 and no fold's two-seed mean is below 0.

Run from the repository root: `.venv/bin/python benchmark/trials/fold_verdict.py RUNS_DIR LABEL`, where RUNS_DIR holds
`tune_FOLD_sSEED.json` from `afforddex tune-afm` (the trial's run_trial.sh writes them).
"""
import json
import sys
from pathlib import Path

import numpy as np

FOLDS = ("open_set_a_dev", "open_set_a_dev2", "open_set_a_dev3")
BASELINE = {0: "benchmark/trials/afm_mean_map_folds/tune_fold{n}_flow.json",
            1: "benchmark/trials/afm_seed1_folds/tune_fold{n}.json"}


def shipped_setting(path: str) -> float:
    rows = json.loads(Path(path).read_text())["rows"]
    return next(r["point_iou"] for r in rows if r["temperature"] == 1 and r["neighbours"] == 32
                and abs(r["level"] - 0.3) < 1e-9 and not r.get("otsu"))


def main(runs: Path, label: str) -> None:
    diffs = {}
    print(f"| seed | fold | baseline | {label} | difference |\n|---|---|---|---|---|")
    for seed in (0, 1):
        for n, fold in enumerate(FOLDS, start=1):
            base = shipped_setting(BASELINE[seed].format(n=n))
            new = shipped_setting(str(runs / f"tune_{fold}_s{seed}.json"))
            diffs[(seed, n)] = new - base
            print(f"| {seed} | {n} | {base:.4f} | {new:.4f} | {new - base:+.4f} |")
    mean = float(np.mean(list(diffs.values())))
    two_seed = {n: (diffs[(0, n)] + diffs[(1, n)]) / 2 for n in (1, 2, 3)}
    print(f"six differences: mean {mean:+.4f}; two-seed mean difference per fold: "
          + ", ".join(f"{n}: {d:+.4f}" for n, d in two_seed.items()))
    print("gain by the rule:", mean >= 0.01 and min(two_seed.values()) >= 0)


if __name__ == "__main__":
    main(Path(sys.argv[1]), sys.argv[2] if len(sys.argv) > 2 else "candidate")
