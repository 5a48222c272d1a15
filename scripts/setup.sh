#!/usr/bin/env bash
# The README's first command: install what is missing, build, run the default planning run
# (plan scenario1 in ODE, then execute the plan 20 times under the scene's pose uncertainty).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
kpmp=./build/apps/kpmp/kpmp
plan=build/scenario1_plan.json
status=0
"$kpmp" plan configs/runs/scenario1.yaml --out "$plan" || status=$?
case $status in
  0) "$kpmp" execute "$plan" --trials 20 ;;
  3) echo "kpmp: no plan within the run's time limit (exit 3); try another --seed or a longer --time" ;;
  *) exit "$status" ;;
esac
