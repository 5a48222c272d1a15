#!/bin/sh
# usage: cli_execute_notes.sh KPMP SOURCE_DIR WORK_DIR
# kpmp execute says when its trials cannot measure robustness (no uncertainty: every trial is one
# replay, or a sigma that draws objects off the table) and reports the nominal trial of --nominal
# on a line of its own.
set -u
kpmp=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" || exit 1
"$kpmp" plan "$src/configs/runs/scenario1.yaml" --iterations 5 --threads 1 --quiet --out "$work/plan.json" >/dev/null 2>&1
[ $? -eq 3 ] || { echo "planning failed"; exit 1; }
"$kpmp" execute "$work/plan.json" --approximate --trials 2 --sigma 0 >"$work/out" 2>&1 || { cat "$work/out"; exit 1; }
grep -q "^note: the uncertainty is 0, so every trial replays the same start" "$work/out" || { echo "no zero-sigma note"; cat "$work/out"; exit 1; }
"$kpmp" execute "$work/plan.json" --approximate --trials 2 --nominal >"$work/out" 2>&1 || { cat "$work/out"; exit 1; }
grep -q "^note: the uncertainty is 0" "$work/out" && { echo "zero-sigma note with the scene's sigma"; cat "$work/out"; exit 1; }
grep -q "^trial 0 (the nominal start, unperturbed): " "$work/out" || { echo "no nominal line"; cat "$work/out"; exit 1; }
# A sigma far beyond the table draws objects off it: the failures are the draws', and it says so.
"$kpmp" execute "$work/plan.json" --approximate --trials 3 --sigma 1 >"$work/out" 2>&1 || { cat "$work/out"; exit 1; }
grep -q "^note: [1-3] of 3 trials had an object fall at their first step: their start draws put it off the table top (is --sigma too large" "$work/out" ||
  { echo "no drawn-off-the-table note"; cat "$work/out"; exit 1; }
rm -rf "$work"
