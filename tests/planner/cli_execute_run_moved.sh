#!/bin/sh
# usage: cli_execute_run_moved.sh KPMP SOURCE_DIR WORK_DIR
# A plan whose recorded run file is gone (the plan was moved to another checkout) is refused
# with exit 2 at the plan's run.path, saying to pass --run, and replays with --run.
set -u
kpmp=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" || exit 1
sed "s#\.\./#$src/configs/#g" "$src/configs/runs/scenario1.yaml" > "$work/run.yaml" || exit 1
"$kpmp" plan "$work/run.yaml" --iterations 5 --threads 1 --quiet --out "$work/plan.json" >/dev/null 2>&1
[ $? -eq 3 ] || { echo "planning failed"; exit 1; }
mv "$work/run.yaml" "$work/moved.yaml" || exit 1
"$kpmp" execute "$work/plan.json" --approximate --trials 1 >/dev/null 2>"$work/err"
rc=$?
[ $rc -eq 2 ] || { echo "exit $rc, expected 2"; cat "$work/err"; exit 1; }
grep -q "plan.json: run.path: the run file the plan was made with, .*run.yaml, does not exist (moved?); pass --run" "$work/err" ||
  { echo "message:"; cat "$work/err"; exit 1; }
"$kpmp" execute "$work/plan.json" --approximate --trials 1 --run "$work/moved.yaml" >/dev/null 2>"$work/err"
rc=$?
[ $rc -eq 0 ] || { echo "with --run: exit $rc"; cat "$work/err"; exit 1; }
rm -rf "$work"
