#!/bin/sh
# usage: cli_execute_knowledge_changed.sh KPMP SOURCE_DIR WORK_DIR
# kpmp execute reasons K_m again from the run's knowledge files: after the rules file is edited,
# a plan made before is refused (exit 2, naming the rules file), not replayed against other
# manipulation regions. And a --run other than the plan's own is named in a note: its physics,
# goal and validity keys are not the ones the replay uses. Works on a copy of configs/.
set -u
kpmp=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" || exit 1
cp -r "$src/configs/runs" "$src/configs/scenes" "$src/configs/knowledge" "$src/configs/robots" "$work/" || exit 1
"$kpmp" plan "$work/runs/scenario1.yaml" --iterations 20 --threads 1 --quiet --out "$work/plan.json" >/dev/null 2>&1
rc=$?
if [ $rc -ne 0 ] && [ $rc -ne 3 ]; then echo "plan: exit $rc"; exit 1; fi
"$kpmp" execute "$work/plan.json" --approximate --trials 1 >/dev/null 2>"$work/err" || { echo "execute before the edit failed"; cat "$work/err"; exit 1; }
sed 's/time_step: 0.005/time_step: 0.004/' "$work/runs/scenario1.yaml" > "$work/runs/alt.yaml" || exit 1
"$kpmp" execute "$work/plan.json" --run "$work/runs/alt.yaml" --approximate --trials 1 >/dev/null 2>"$work/err" || { echo "execute --run alt failed"; cat "$work/err"; exit 1; }
grep -q 'is not the run file the plan was made with' "$work/err" || { echo "no note about the other run file"; cat "$work/err"; exit 1; }
"$kpmp" execute "$work/plan.json" --run "$work/runs/scenario1.yaml" --approximate --trials 1 >/dev/null 2>"$work/err" || exit 1
if grep -q 'is not the run file' "$work/err"; then echo "a note for the plan's own run file"; exit 1; fi
echo "% an edit after planning" >> "$work/knowledge/reasoning.pl"
"$kpmp" execute "$work/plan.json" --approximate --trials 1 >/dev/null 2>"$work/err"
rc=$?
if [ $rc -ne 2 ]; then echo "execute after the edit: exit $rc, expected 2"; cat "$work/err"; exit 1; fi
grep -q 'reasoning.pl' "$work/err" && grep -q 'changed since the plan' "$work/err" || { echo "unexpected message"; cat "$work/err"; exit 1; }
exit 0
