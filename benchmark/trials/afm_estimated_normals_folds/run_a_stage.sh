#!/usr/bin/env bash
# The estimated-normals trial's A stage (docs/models.md), run only after a gain on the folds: give the Open Set A AFM
# that run_trial.sh trained the shipped inference settings, check the demo with it in the shipped AFM's place, then
# score it once on A's unseen categories' whole test set. The shipped files are put back in every case.
# Usage: benchmark/trials/afm_estimated_normals_folds/run_a_stage.sh RUNS_DIR
set -euo pipefail
runs=${1:?usage: run_a_stage.sh RUNS_DIR}
af=.venv/bin/afforddex
ck=afforddex_core/checkpoints/leap_right_open_set_a
$af calibrate-afm "$runs/open_set_a_s0/model.pt" --temperature 1 --neighbours 32 --level 0.3 --out "$runs/afm_a.pt"
mkdir -p "$runs/shipped_backup"
cp $ck/afm.pt $ck/afm.md "$runs/shipped_backup/"
restore() { cp "$runs/shipped_backup/afm.pt" "$runs/shipped_backup/afm.md" $ck/; }
trap restore EXIT
cp "$runs/afm_a.pt" $ck/afm.pt
$af demo --out "$runs/demo" > "$runs/demo.log" 2>&1 && echo "demo passed" || { echo "demo FAILED"; exit 1; }
restore
trap - EXIT
$af eval models --affordance-only --stride 1 --afm "$runs/afm_a.pt" --out "$runs/eval_a_whole_test.json" \
  > "$runs/eval_a.log" 2>&1
echo "eval done: $runs/eval_a_whole_test.json"
