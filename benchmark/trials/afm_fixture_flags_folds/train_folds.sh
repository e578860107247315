#!/bin/sh
# The fixture-flag trial's models (docs/models.md, "The gate's flag as a point feature"): seeds 0 and 1 of the 5-epoch
# fold command with --fixture-flags on each of the three folds, and the Open Set A model of the same command (seed 0,
# as the shipped AFM), seven at once, one thread each. The A model is scored only after a fold gain (a_stage.sh).
# Resumable: run it again after a stop and each run goes on from its last finished epoch.
# Run from the repository root: benchmark/trials/afm_fixture_flags_folds/train_folds.sh RUNS
runs=${1:-runs/flags}
mkdir -p "$runs"
for f in 1 2 3; do
  split=open_set_a_dev; [ $f = 1 ] || split=open_set_a_dev$f
  for s in 0 1; do
    .venv/bin/afforddex train afm --split $split --normals --mask-category --fixture-flags --epochs 5 --seed $s \
      --threads 1 --resume --out "$runs/s${s}_fold$f" > "$runs/s${s}_fold$f.log" 2>&1 &
  done
done
.venv/bin/afforddex train afm --split open_set_a --normals --mask-category --fixture-flags --epochs 5 --seed 0 \
  --threads 1 --resume --out "$runs/a_s0" > "$runs/a_s0.log" 2>&1 &
wait
