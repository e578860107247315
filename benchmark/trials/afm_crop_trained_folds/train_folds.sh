#!/bin/sh
# The crop-trained trial's fold models (docs/models.md, "The AFM trained on the cloud without its fixtures"): seeds 0
# and 1 of the 5-epoch fold command with --crop-fixtures on each of the three folds, six at once, one thread each.
# Resumable: run it again after a stop and each run goes on from its last finished epoch.
# Run from the repository root: benchmark/trials/afm_crop_trained_folds/train_folds.sh RUNS
runs=${1:-runs/crop_trained}
mkdir -p "$runs"
for f in 1 2 3; do
  split=open_set_a_dev; [ $f = 1 ] || split=open_set_a_dev$f
  for s in 0 1; do
    .venv/bin/afforddex train afm --split $split --normals --mask-category --crop-fixtures --epochs 5 --seed $s \
      --threads 1 --resume --out "$runs/s${s}_fold$f" > "$runs/s${s}_fold$f.log" 2>&1 &
  done
done
wait
