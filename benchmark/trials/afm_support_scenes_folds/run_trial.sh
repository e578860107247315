#!/bin/sh
# The support-scenes trials (docs/models.md): the four segmenters at once, one thread each, then the paired fold
# score on the gate trials' cached maps. Run from the repository root:
#   benchmark/trials/afm_support_scenes_folds/run_trial.sh runs/sup_scenes dataset/support_scenes        # first rule
#   benchmark/trials/afm_support_scenes_folds/run_trial.sh runs/sup_swapped runs/support_scenes_swapped  # second
# (the first's scenes: `afforddex data support-scenes --shelves 20 --out dataset/support_scenes`; the second's:
# `afforddex data support-scenes --shelves 0 --out runs/support_scenes_swapped`; the cached
# maps: benchmark/trials/afm_support_gate_folds/cache_maps.py into runs/gate_cache)
set -e
runs=$1 scenes=$2
mkdir -p "$runs"
for s in open_set_a_dev open_set_a_dev2 open_set_a_dev3 open_set_a; do
  .venv/bin/afforddex train support --split $s --seed 0 --threads 1 --support-scenes "$scenes" --out "$runs/$s" \
    > "$runs/$s.log" 2>&1 &
done
wait
OMP_NUM_THREADS=1 .venv/bin/python benchmark/trials/afm_support_gate_folds/score.py runs/gate_cache "$runs" > "$runs/scores.json"
head -2 "$runs/scores.json"
