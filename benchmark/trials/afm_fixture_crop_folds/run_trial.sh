#!/bin/sh
# The fixture-crop trial's fold stage: the six fold models' cropped maps at once, one thread each.
# Run from the repository root: benchmark/trials/afm_fixture_crop_folds/run_trial.sh RUNS
runs=${1:-runs/crop}
mkdir -p "$runs"
for f in 1 2 3; do
  OMP_NUM_THREADS=1 .venv/bin/python benchmark/trials/afm_fixture_crop_folds/crop_maps.py $f \
    benchmark/trials/afm_mean_map_folds/afm_fold$f.pt "$runs/crop_seed0_fold$f.json" > "$runs/seed0_fold$f.log" 2>&1 &
  OMP_NUM_THREADS=1 .venv/bin/python benchmark/trials/afm_fixture_crop_folds/crop_maps.py $f \
    benchmark/trials/afm_seed1_folds/afm_fold$f.pt "$runs/crop_seed1_fold$f.json" > "$runs/seed1_fold$f.log" 2>&1 &
done
wait
.venv/bin/python benchmark/trials/afm_fixture_crop_folds/verdict.py "$runs"
