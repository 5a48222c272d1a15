#!/bin/sh
# usage: cli_plan_set.sh KPMP SOURCE_DIR WORK_DIR
# kpmp plan --set NAME=VALUE (before or after the run file, repeatable, the last one of a name
# winning) plans with the override and records it in the plan's resolved config; the dedicated
# flags win over it; an unknown name is refused naming --set and listing the known ones.
set -u
kpmp=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" || exit 1
run=$src/configs/runs/scenario1.yaml
"$kpmp" plan --set push_pad_inset=1 "$run" --set robustness_threshold=0.9 --set bias=0.5 --set bias=0.2 \
  --set threads=1 --threads 2 --iterations 3 --out "$work/plan.json" >"$work/out" 2>&1
rc=$?
[ $rc -eq 3 ] || { echo "plan: exit $rc, expected 3 (not solved in 3 iterations)"; cat "$work/out"; exit 1; }
for want in '"push_pad_inset": 1' '"robustness_threshold": 0.9' '"bias": 0.2' '"threads": 2'; do
  grep -q "$want" "$work/plan.json" || { echo "plan file lacks $want"; exit 1; }
done
grep -q -- '--set push_pad_inset=1' "$work/out" || { echo "the overrides are not shown"; cat "$work/out"; exit 1; }
# The run file's own values without --set.
"$kpmp" plan "$run" --iterations 3 --quiet --out "$work/plain.json" >/dev/null 2>&1
grep -q '"push_pad_inset": 0' "$work/plain.json" || { echo "default push_pad_inset"; exit 1; }
grep -q '"bias": 0.3' "$work/plain.json" || { echo "default bias"; exit 1; }
# A plan made with overrides executes from its recorded config.
"$kpmp" execute "$work/plan.json" --approximate --trials 1 >/dev/null 2>"$work/err" || { echo "execute"; cat "$work/err"; exit 1; }
"$kpmp" plan "$run" --set nonsense=1 --iterations 3 --quiet >/dev/null 2>"$work/err"
rc=$?
[ $rc -eq 2 ] || { echo "unknown name: exit $rc"; exit 1; }
grep -q -- '--set nonsense: unknown parameter (known: bias, robustness_threshold' "$work/err" || { cat "$work/err"; exit 1; }
rm -rf "$work"
