#!/usr/bin/env bash
# The tail-mean trial's fold stage (docs/models.md): train the three fold AFMs at once with --average-last 0.5,
# then score each run's mean (model.pt) and last step (model_unaveraged.pt) at the shipped inference settings.
# Usage: benchmark/trials/afm_tail_average_folds/run_folds.sh RUNS_DIR [SEED]   (resumable: a finished run is skipped)
set -euo pipefail
runs=${1:?usage: run_folds.sh RUNS_DIR [SEED]}
seed=${2:-0}
af=.venv/bin/afforddex
mkdir -p "$runs"
for fold in open_set_a_dev open_set_a_dev2 open_set_a_dev3; do
  [ -f "$runs/$fold/model.pt" ] && continue
  OMP_NUM_THREADS=1 $af train afm --split $fold --normals --mask-category --epochs 5 --seed $seed --threads 1 \
    --average-last 0.5 --out "$runs/$fold" --resume > "$runs/train_$fold.log" 2>&1 &
done
wait
for fold in open_set_a_dev open_set_a_dev2 open_set_a_dev3; do
  for file in model model_unaveraged; do
    [ -f "$runs/tune_${fold}_$file.json" ] && continue
    OMP_NUM_THREADS=1 $af tune-afm "$runs/$fold/$file.pt" --split $fold --temperatures 1 --levels 0.3 \
      --neighbours 32 --no-otsu --out "$runs/tune_${fold}_$file.json" > "$runs/tune_${fold}_$file.log" 2>&1 &
  done
  wait
done
