#!/bin/sh
# usage: cli_plan_without_scene_hash.sh KPMP SOURCE_DIR WORK_DIR
# A plan whose scene hash was emptied (so the changed-scene check would be skipped) is refused
# with exit 2 naming scene.hash, also when executed against another run's scene.
set -u
kpmp=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" || exit 1
plan=$work/plan.json
"$kpmp" plan "$src/configs/runs/scenario1.yaml" --iterations 5 --threads 1 --quiet --out "$plan" >/dev/null 2>&1
[ $? -eq 3 ] || { echo "planning failed"; exit 1; }
hash=$(sed -n 's/.*"hash": *"\([0-9a-f]*\)".*/\1/p' "$plan" | sed -n 2p)  # run, scene, start
[ -n "$hash" ] || { echo "no scene hash in the plan"; exit 1; }
grep -q "\"hash\": \"$hash\"" "$plan" || exit 1
for value in '' 'xyz' '0123'; do
  sed "s/\"hash\": \"$hash\"/\"hash\": \"$value\"/" "$plan" > "$work/edited.json"
  for run in "" "--run $src/configs/runs/scenario2.yaml"; do
    # shellcheck disable=SC2086
    "$kpmp" execute "$work/edited.json" --approximate --trials 1 $run >/dev/null 2>"$work/err"
    rc=$?
    [ $rc -eq 2 ] || { echo "hash '$value' $run: exit $rc, expected 2"; cat "$work/err"; exit 1; }
    grep -q "edited.json.*scene.hash" "$work/err" || { echo "hash '$value': message"; cat "$work/err"; exit 1; }
  done
done
rm -rf "$work"
