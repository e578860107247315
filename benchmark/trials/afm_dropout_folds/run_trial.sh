#!/usr/bin/env bash
# The dropout trial (docs/models.md): train the three fold AFMs of seeds 0 and 1 and the Open Set A AFM
# (seed 0, ready should the folds pass) at once with --dropout 0.1, then score each fold model at the shipped
# inference settings. Usage: benchmark/trials/afm_dropout_folds/run_trial.sh RUNS_DIR
# (resumable: a finished run or tuning is skipped).
# As run on 2026-12-24 the tunings were started by hand with the same tune-afm command as each fold model appeared
# (the `wait` below also waits for the Open Set A run, which was then stopped unscored).
set -euo pipefail
runs=${1:?usage: run_trial.sh RUNS_DIR}
af=.venv/bin/afforddex
mkdir -p "$runs"
train() {  # split seed
  [ -f "$runs/$1_s$2/model.pt" ] && return 0
  OMP_NUM_THREADS=1 $af train afm --split "$1" --normals --dropout 0.1 --mask-category --epochs 5 --seed "$2" \
    --threads 1 --out "$runs/$1_s$2" --resume > "$runs/train_$1_s$2.log" 2>&1
}
for seed in 0 1; do
  for fold in open_set_a_dev open_set_a_dev2 open_set_a_dev3; do train $fold $seed & done
done
train open_set_a 0 &
wait
for seed in 0 1; do
  for fold in open_set_a_dev open_set_a_dev2 open_set_a_dev3; do
    [ -f "$runs/tune_${fold}_s$seed.json" ] && continue
    OMP_NUM_THREADS=1 $af tune-afm "$runs/${fold}_s$seed/model.pt" --split $fold --temperatures 1 --levels 0.3 \
      --neighbours 32 --no-otsu --out "$runs/tune_${fold}_s$seed.json" > "$runs/tune_${fold}_s$seed.log" 2>&1 &
  done
  wait
done
