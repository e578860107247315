#!/bin/sh
# The A stage of the known-fixture rule (docs/models.md, "Known fixtures"), run only after a fold gain: the gate set
# in the shipped AFM, the demo with it, then one score on A's unseen categories' whole test set.
# Run from the repository root: benchmark/trials/afm_fixture_gate_folds/a_stage.sh RUNS
set -e
runs=${1:-runs/fx}
ck=afforddex_core/checkpoints/leap_right_open_set_a
mkdir -p "$runs/gated" "$runs/shipped_backup"
.venv/bin/afforddex calibrate-afm $ck/afm.pt --fixtures all --out "$runs/gated/afm.pt"
cp $ck/afm.pt $ck/afm.md "$runs/shipped_backup/"
restore() { cp "$runs/shipped_backup/afm.pt" "$runs/shipped_backup/afm.md" $ck/; }
trap restore EXIT
cp "$runs/gated/afm.pt" $ck/afm.pt
.venv/bin/afforddex demo --out "$runs/gated/demo" > "$runs/gated/demo.log" 2>&1 && echo demo passed || { echo demo FAILED; exit 1; }
restore
trap - EXIT
git diff --stat $ck
.venv/bin/afforddex eval models --affordance-only --stride 1 --afm "$runs/gated/afm.pt" \
  --out "$runs/gated/eval_a_whole_test.json" > "$runs/gated/eval.log" 2>&1
echo eval done
