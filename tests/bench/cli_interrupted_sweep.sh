#!/bin/sh
# A sweep interrupted by a signal to the kpmp bench process alone (not its process group) ends
# its worker too, says how to resume, and a resumed sweep finishes.
# usage: cli_interrupted_sweep.sh KPMP SOURCE_DIR WORK_DIR
set -u
kpmp=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
"$kpmp" bench "$src/configs/bench/smoke.yaml" --out "$work/out" --jobs 1 --no-plots > "$work/log" 2>&1 &
parent=$!
# Wait for the first worker (at most 60 s).
i=0
while ! pgrep -f -- "--worker-out $work/out" > /dev/null; do
  i=$((i + 1)); [ $i -gt 600 ] && { echo "no worker started"; kill $parent; exit 1; }
  sleep 0.1
done
kill -INT $parent
wait $parent; rc=$?
[ $rc -ne 0 ] || { echo "the interrupted sweep exited 0"; exit 1; }
i=0
while pgrep -f -- "--worker-out $work/out" > /dev/null; do
  i=$((i + 1)); [ $i -gt 50 ] && { echo "the worker outlived its sweep by 5 s"; exit 1; }
  sleep 0.1
done
grep -q "interrupted; the finished runs are kept in $work/out/results.csv" "$work/log" || { cat "$work/log"; exit 1; }
"$kpmp" bench "$src/configs/bench/smoke.yaml" --out "$work/out" --jobs 1 --no-plots --resume > "$work/log2" 2>&1 || { cat "$work/log2"; exit 1; }
grep -q "run(s) done" "$work/log2" || { cat "$work/log2"; exit 1; }
echo ok
