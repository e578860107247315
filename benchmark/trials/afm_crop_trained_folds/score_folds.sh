#!/bin/sh
# The crop-trained trial's fold stage: each fold model's held-out maps read on the points the known-fixture gate keeps
# (the crop trial's crop_maps.py, the shipped settings), six at once, then the crop trial's verdict against the gated
# arm of the baseline fold models. Run from the repository root after train_folds.sh:
# benchmark/trials/afm_crop_trained_folds/score_folds.sh RUNS
runs=${1:-runs/crop_trained}
for f in 1 2 3; do
  for s in 0 1; do
    OMP_NUM_THREADS=1 .venv/bin/python benchmark/trials/afm_fixture_crop_folds/crop_maps.py $f \
      "$runs/s${s}_fold$f/model.pt" "$runs/crop_seed${s}_fold$f.json" > "$runs/score_s${s}_fold$f.log" 2>&1 &
  done
done
wait
.venv/bin/python benchmark/trials/afm_fixture_crop_folds/verdict.py "$runs"
