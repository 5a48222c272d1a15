#!/bin/sh
# Settled free-motion trials (planner/free_motion.h) against trials simulated to their end: the
# same runs with an iteration budget (deterministic), each plan's steps, time and whether the
# two plans are the same edge for edge (confidence and end-state hash).
# Usage: bench/free_motion_trials.sh KPMP_BINARY OUT_DIR [ITERATIONS] [SEEDS]
set -eu
kpmp=$1
out=$2
iterations=${3:-1500}
seeds=${4:-"1 2 3"}
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
table="$out/free_motion_trials.tsv"
printf 'run\tengine\tseed\tsolved\titerations\tsteps_full\tsteps_settled\ttime_full\ttime_settled\tsettled_edges\tsame_plan\n' > "$table.tmp"
field() { sed -n "s/.*\"$2\": *\([0-9.e+-]*\).*/\1/p" "$1" | head -1; }
for run in scenario1 scenario2 scenario3 real_robot; do
  for engine in ode bullet; do
    for seed in $seeds; do
      for mode in full settled; do
        flag=""; [ "$mode" = full ] && flag="--full-trials"
        "$kpmp" plan "$root/configs/runs/$run.yaml" --engine "$engine" --seed "$seed" --iterations "$iterations" \
          --threads 2 --quiet $flag --out "$out/$run.$engine.$seed.$mode.json" > /dev/null || true
      done
      python3 - "$out/$run.$engine.$seed" "$run" "$engine" "$seed" >> "$table.tmp" <<'PY'
import json, sys
base, run, engine, seed = sys.argv[1:]
f = json.load(open(base + ".full.json")); s = json.load(open(base + ".settled.json"))
fs, ss = f["statistics"], s["statistics"]
same = len(f["edges"]) == len(s["edges"]) and all(
    a["confidence"] == b["confidence"] and a["state_hash"] == b["state_hash"] for a, b in zip(f["edges"], s["edges"]))
print("\t".join(map(str, [run, engine, seed, fs["solved"], fs["iterations"], fs["steps"], ss["steps"],
                          round(fs["planning_time"], 2), round(ss["planning_time"], 2), ss.get("settled_edges", 0),
                          same and fs["iterations"] == ss["iterations"]])))
PY
    done
  done
done
mv "$table.tmp" "$table"
column -t "$table"
