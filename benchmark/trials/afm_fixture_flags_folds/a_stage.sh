#!/bin/sh
# The A stage of the fixture-flag rule (docs/models.md, "The gate's flag as a point feature"), run only after a fold
# gain, for the chosen arm (ARM: flags_gated or flags, score.py's verdict): the A model given the shipped settings
# (and the gate for flags_gated), the demo with it in the shipped AFM's place, then one score on A's unseen categories'
# whole test set. Run from the repository root: benchmark/trials/afm_fixture_flags_folds/a_stage.sh RUNS ARM
set -e
runs=${1:-runs/flags}
arm=${2:?name the chosen arm: flags_gated or flags}
case $arm in flags_gated) fixtures=all ;; flags) fixtures=none ;; *) echo "unknown arm $arm"; exit 2 ;; esac
ck=afforddex_core/checkpoints/leap_right_open_set_a
out="$runs/a_$arm"
mkdir -p "$out" "$runs/shipped_backup"
.venv/bin/afforddex calibrate-afm "$runs/a_s0/model.pt" --from-tuning docs/afm_tuning_three_folds.json \
  --fixtures $fixtures --chosen-on "the three development folds of Open Set A (docs/afm_tuning_three_folds.json)" \
  --out "$out/afm.pt"
cp $ck/afm.pt $ck/afm.md "$runs/shipped_backup/"
restore() { cp "$runs/shipped_backup/afm.pt" "$runs/shipped_backup/afm.md" $ck/; }
trap restore EXIT
cp "$out/afm.pt" $ck/afm.pt
.venv/bin/afforddex demo --out "$out/demo" > "$out/demo.log" 2>&1 && echo demo passed || { echo demo FAILED; exit 1; }
restore
trap - EXIT
git diff --stat $ck
.venv/bin/afforddex eval models --affordance-only --stride 1 --afm "$out/afm.pt" \
  --out "$out/eval_a_whole_test.json" > "$out/eval.log" 2>&1
echo eval done
