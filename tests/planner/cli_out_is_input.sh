#!/bin/sh
# usage: cli_out_is_input.sh KPMP SOURCE_DIR WORK_DIR
# kpmp plan --out naming one of the plan's own inputs (the run file, its scene, the URDF, the
# knowledge files; under another spelling or through a symlinked directory too) is refused with
# exit 2 before planning, and the file is left as it was. Works on a copy of configs/ so a
# failure cannot clobber the sources.
set -u
kpmp=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" || exit 1
cp -r "$src/configs/runs" "$src/configs/scenes" "$src/configs/knowledge" "$src/configs/robots" "$work/" || exit 1
ln -s "$work" "$work/alias" || exit 1
for f in runs/scenario1.yaml scenes/scenario1.yaml robots/kuka_lwr_gripper.urdf knowledge/kpmp.owl \
         knowledge/reasoning.pl scenes/../runs/scenario1.yaml alias/scenes/scenario1.yaml; do
  "$kpmp" plan "$work/runs/scenario1.yaml" --iterations 5 --threads 1 --quiet --out "$work/$f" >/dev/null 2>"$work/err"
  rc=$?
  if [ $rc -ne 2 ]; then echo "--out $f: exit $rc, expected 2"; cat "$work/err"; exit 1; fi
  grep -q 'an input of this command' "$work/err" || { echo "--out $f: unexpected message"; cat "$work/err"; exit 1; }
  real=$(echo "$f" | sed 's|^alias/||; s|^scenes/\.\./||')
  cmp -s "$work/$real" "$src/configs/$real" || { echo "--out $f: $real was modified"; exit 1; }
done
# A relative --out that is the run file given relatively.
cd "$work/runs" || exit 1
"$kpmp" plan scenario1.yaml --iterations 5 --threads 1 --quiet --out scenario1.yaml >/dev/null 2>&1
rc=$?
[ $rc -eq 2 ] || { echo "relative --out = run file: exit $rc"; exit 1; }
cmp -s scenario1.yaml "$src/configs/runs/scenario1.yaml" || { echo "relative: run file modified"; exit 1; }
# Any other file is still written.
"$kpmp" plan scenario1.yaml --iterations 5 --threads 1 --quiet --out "$work/plan.json" >/dev/null 2>&1
rc=$?
[ $rc -eq 3 ] && [ -s "$work/plan.json" ] || { echo "--out plan.json: exit $rc"; exit 1; }
rm -rf "$work"
