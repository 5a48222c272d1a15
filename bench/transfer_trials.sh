#!/bin/sh
# Cross-engine agreement: plans made in each engine with an iteration budget (deterministic),
# each executed 20 times in both engines from the bench's execution stream (seed + 1000003),
# judged by the task. One TSV row per plan.
# Usage: bench/transfer_trials.sh KPMP_BINARY OUT_DIR [ITERATIONS] [SEEDS] [RUNS]
set -eu
kpmp=$1
out=$2
iterations=${3:-3000}
seeds=${4:-"1 2 3 4 5 6"}
runs=${5:-"scenario1 real_robot scenario3"}
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
table="$out/transfer_trials.tsv"
printf 'run\tplan_engine\tseed\tsolved\titerations\tsuccess_ode\tsuccess_bullet\n' > "$table.tmp"
successes() { "$kpmp" execute "$1" --engine "$2" --trials 20 --seed "$3" 2>/dev/null |
              sed -n 's/^success[^:]*: \([0-9]*\)\/20.*/\1/p'; }
for run in $runs; do
  for engine in ode bullet; do
    for seed in $seeds; do
      plan="$out/$run.$engine.$seed.json"
      "$kpmp" plan "$root/configs/runs/$run.yaml" --engine "$engine" --seed "$seed" --iterations "$iterations" \
        --time 100000 --threads 2 --quiet --out "$plan" > /dev/null 2>&1 || true
      solved=$(python3 -c "import json,sys; s=json.load(open(sys.argv[1]))['statistics']; print(int(s['solved']), s['iterations'])" "$plan")
      set -- $solved
      if [ "$1" = 1 ]; then
        e=$((seed + 1000003))
        printf '%s\t%s\t%s\t1\t%s\t%s\t%s\n' "$run" "$engine" "$seed" "$2" "$(successes "$plan" ode $e)" \
          "$(successes "$plan" bullet $e)" >> "$table.tmp"
      else
        printf '%s\t%s\t%s\t0\t%s\t\t\n' "$run" "$engine" "$seed" "$2" >> "$table.tmp"
      fi
    done
  done
done
mv "$table.tmp" "$table"
echo "wrote $table"
