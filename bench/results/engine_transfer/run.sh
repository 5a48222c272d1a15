#!/bin/bash
# usage: run.sh BINARY TAG scene...
K=$1; tag=$2; shift 2
cd /tmp/s12/xo; mkdir -p out
for run in "$@"; do for s in 1 2 3 4 5 6; do
  f=out/${tag}_$(basename $run .yaml)_$s
  $K plan configs/runs/$run --engine bullet --seed $s --iterations 3000 --time 300 --threads 2 --out $f.json > $f.log 2>&1
  if grep -q "^SOLVED" $f.log; then
    b=$($K execute $f.json --engine bullet --trials 20 --seed $((s+1000003)) 2>&1 | grep "^success" | sed -E 's/.*: ([0-9]+)\/20.*/\1/')
    o=$($K execute $f.json --engine ode --trials 20 --seed $((s+1000003)) 2>&1 | grep "^success" | sed -E 's/.*: ([0-9]+)\/20.*/\1/')
    echo "$tag $run seed $s: $(grep -oE '[0-9]+ iterations' $f.log) bullet $b ode $o"
  else echo "$tag $run seed $s: unsolved"; fi
done; done
