#!/bin/sh
# The A stage of the crop-trained rule (docs/models.md, "The AFM trained on the cloud without its fixtures"), run only
# after a fold gain: the Open Set A model of the same command (RUNS/open_set_a/model.pt) given the shipped settings and
# the gate, the demo with it in place of the shipped AFM, then one score on A's unseen categories' whole test set.
# Run from the repository root: benchmark/trials/afm_crop_trained_folds/a_stage.sh RUNS
set -e
runs=${1:-runs/crop_trained}
ck=afforddex_core/checkpoints/leap_right_open_set_a
mkdir -p "$runs/a_stage" "$runs/shipped_backup"
.venv/bin/afforddex calibrate-afm "$runs/open_set_a/model.pt" --temperature 1 --neighbours 32 --level 0.3 \
  --fixtures all --chosen-on "the shipped AFM's settings (three folds of held-out categories, 2026-12-21)" \
  --out "$runs/a_stage/afm.pt"
cp $ck/afm.pt $ck/afm.md "$runs/shipped_backup/"
restore() { cp "$runs/shipped_backup/afm.pt" "$runs/shipped_backup/afm.md" $ck/; }
trap restore EXIT
cp "$runs/a_stage/afm.pt" $ck/afm.pt
.venv/bin/afforddex demo --out "$runs/a_stage/demo" > "$runs/a_stage/demo.log" 2>&1 && echo demo passed || { echo demo FAILED; exit 1; }
restore
trap - EXIT
git diff --stat $ck
.venv/bin/afforddex eval models --affordance-only --stride 1 --afm "$runs/a_stage/afm.pt" \
  --out "$runs/a_stage/eval_a_whole_test.json" > "$runs/a_stage/eval.log" 2>&1
echo eval done
