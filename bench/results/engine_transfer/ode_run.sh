#!/bin/bash
# ODE plans (same with either binary), executed in Bullet by the old and the v3 binary.
cd /tmp/s12/xo; mkdir -p out
while pgrep -f "run.sh /tmp/s12/kpmp_v3" > /dev/null; do sleep 10; done
for run in scenario1.yaml real_robot.yaml scenario3.yaml; do for s in 1 2 3 4 5 6; do
  f=out/ode_$(basename $run .yaml)_$s
  /tmp/s12/kpmp_v3 plan configs/runs/$run --engine ode --seed $s --iterations 3000 --time 300 --threads 2 --out $f.json > $f.log 2>&1
  if grep -q "^SOLVED" $f.log; then
    o=$(/tmp/s12/kpmp_v3 execute $f.json --engine ode --trials 20 --seed $((s+1000003)) 2>&1 | grep "^success" | sed -E 's/.*: ([0-9]+)\/20.*/\1/')
    bo=$(/tmp/probe12/kpmp execute $f.json --engine bullet --trials 20 --seed $((s+1000003)) 2>&1 | grep "^success" | sed -E 's/.*: ([0-9]+)\/20.*/\1/')
    bn=$(/tmp/s12/kpmp_v3 execute $f.json --engine bullet --trials 20 --seed $((s+1000003)) 2>&1 | grep "^success" | sed -E 's/.*: ([0-9]+)\/20.*/\1/')
    echo "ode $run seed $s: $(grep -oE '[0-9]+ iterations' $f.log | head -1) ode $o bullet_old $bo bullet_v3 $bn"
  else echo "ode $run seed $s: unsolved"; fi
done; done
