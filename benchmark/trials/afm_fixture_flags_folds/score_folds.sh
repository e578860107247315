#!/bin/sh
# The fixture-flag trial's fold stage: each fold model's raw held-out maps (the support-gate trial's cache_maps.py:
# temperature 1, 10 steps, seed 0; the AFM reads the default gate's flags beside the estimated normals), six at once,
# then score.py: both arms at the shipped settings against the gated arm of the baseline fold models.
# Run from the repository root after train_folds.sh: benchmark/trials/afm_fixture_flags_folds/score_folds.sh RUNS
runs=${1:-runs/flags}
for f in 1 2 3; do
  for s in 0 1; do
    OMP_NUM_THREADS=1 .venv/bin/python benchmark/trials/afm_support_gate_folds/cache_maps.py $f \
      "$runs/s${s}_fold$f/model.pt" "$runs/seed${s}_fold$f.pkl" > "$runs/cache_s${s}_fold$f.log" 2>&1 &
  done
done
wait
.venv/bin/python benchmark/trials/afm_fixture_flags_folds/score.py "$runs"
