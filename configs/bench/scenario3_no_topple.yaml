# scenario3 with toppling forbidden: planner_table_r06's protocol on configs/runs/scenario3_no_topple.yaml
# (validity.tilt_limit 0.6 rad in planning and in execution), to compare with that table's
# scenario3 rows, whose plans knock the tall cylinder over.
#
#   kpmp bench configs/bench/scenario3_no_topple.yaml --out bench/results/scenario3_no_topple --jobs 1
name: scenario3-no-topple
description: >-
  KRRT with the defaults on scenario3 with validity.tilt_limit 0.6 rad, ODE and Bullet, 10 seeds,
  T_max = 60 s, two planner threads per run, one run at a time on 2 cores, plans executed 20 times
  in both engines.
runs: [../runs/scenario3_no_topple.yaml]
engines: [ode, bullet]
planners: [krrt]
seeds: 10
time_limit: 60
set: {threads: 2, bias: 0.3, robustness_threshold: 0.6, path_confidence: 0, predicted_candidates: 1, arrangement_bias: 0, approach_clearance: 0}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: robustness
    vary: {robustness_threshold: [0.6]}
