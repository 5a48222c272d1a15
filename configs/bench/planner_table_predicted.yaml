# planner_table_2threads.yaml with the control search in predicted order (planner.predicted_candidates:
# 1, the default since it was added; planner/krrt.h KrrtSettings::predictedCandidates): the k
# controls are propagated nearest-predicted first until one is valid, instead of all k. The same
# scenes, engines, seeds, T_max = 60 s, two planner threads and one run at a time on 2 cores, each
# solved plan executed 20 times in both engines.
#
#   kpmp bench configs/bench/planner_table_predicted.yaml --out bench/results/planner_table_predicted --jobs 1
name: planner-table-predicted
description: >-
  KRRT at its defaults (R_threshold 0.6, B 0.3, per-edge trials, control search in predicted
  order) on every shipped scene, ODE and Bullet, 10 seeds, T_max = 60 s, two planner threads per
  run and one run at a time on 2 cores, plans executed 20 times in both engines.
runs: [../runs/scenario1.yaml, ../runs/scenario2.yaml, ../runs/scenario3.yaml, ../runs/real_robot.yaml]
engines: [ode, bullet]
planners: [krrt]
seeds: 10
time_limit: 60
set: {threads: 2, bias: 0.3, robustness_threshold: 0.6, path_confidence: 0, predicted_candidates: 1, arrangement_bias: 0, approach_clearance: 0}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: defaults
