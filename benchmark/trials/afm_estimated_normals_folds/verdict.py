"""The estimated-normals trial's verdict by its rule (docs/models.md): each fold model's Point IoU at the shipped
settings (temperature 1, 32 neighbours, level 0.3) against the baseline fold model of the same seed and fold; the
shared script `benchmark/trials/fold_verdict.py` (written after this trial from its first verdict script) does it.

Run from the repository root: `.venv/bin/python benchmark/trials/afm_estimated_normals_folds/verdict.py RUNS_DIR`.
"""
import runpy
import sys

sys.argv = [sys.argv[0], sys.argv[1], "estimated normals"]
runpy.run_path("benchmark/trials/fold_verdict.py", run_name="__main__")
