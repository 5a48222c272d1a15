#!/bin/sh
# usage: cli_execute_every_engine.sh KPMP SOURCE_DIR WORK_DIR
# `kpmp execute --engine ode,bullet` (or `all`) replays the plan in each engine with starts drawn
# from one seed: each engine's block and its summary line match what `--engine E` alone prints.
# A malformed list is exit 2 naming --engine.
set -u
kpmp=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" || exit 1
plan=$work/plan.json
"$kpmp" plan "$src/configs/runs/scenario1.yaml" --iterations 20 --threads 1 --quiet --out "$plan" >/dev/null 2>&1
[ $? -eq 3 ] || { echo "planning failed"; exit 1; }
"$kpmp" execute "$plan" --approximate --trials 3 --engine ode,bullet > "$work/both" 2>&1 || { cat "$work/both"; exit 1; }
"$kpmp" execute "$plan" --approximate --trials 3 --engine all > "$work/all" 2>&1 || { cat "$work/all"; exit 1; }
for engine in ode bullet; do
  "$kpmp" execute "$plan" --approximate --trials 3 --engine $engine > "$work/$engine" 2>&1 || exit 1
  line=$(grep '^success' "$work/$engine")
  [ -n "$line" ] || { echo "no success line for $engine"; exit 1; }
  grep -A1 "executed 3 times in $engine" "$work/both" | grep -qF "$line" ||
    { echo "the $engine block differs from --engine $engine: $line"; cat "$work/both"; exit 1; }
  count=$(echo "$line" | sed 's/^[^:]*: \([0-9]*\/[0-9]*\).*/\1/')
  grep -E "^  $engine +$count " "$work/both" >/dev/null || { echo "no summary line '$engine $count'"; cat "$work/both"; exit 1; }
  grep -q "executed 3 times in $engine" "$work/all" || { echo "--engine all skipped $engine"; exit 1; }
done
grep -q "^summary (planned in ode, 3 trials each" "$work/both" || { echo "no summary"; exit 1; }
for bad in "ode,,bullet" "ode,ode" "ode,physx" ","; do
  "$kpmp" execute "$plan" --approximate --trials 1 --engine "$bad" > /dev/null 2> "$work/err"
  rc=$?
  [ $rc -eq 2 ] && grep -q -- "--engine" "$work/err" || { echo "--engine '$bad': exit $rc"; cat "$work/err"; exit 1; }
done
echo ok
