# planner_table_2threads.yaml with path confidence (planner.path_confidence: 1): the confidence
# trials are carried along the path, so c estimates the whole plan's open-loop success. Same
# scenes, engines, seeds, T_max, two planner threads per run and one run at a time.
#
#   kpmp bench configs/bench/planner_table_path_2threads.yaml --out bench/results/planner_table_path_2threads --jobs 1
name: planner-table-path-2threads
description: >-
  KRRT with path confidence (R_threshold 0.6, B 0.3) on every shipped scene, ODE and
  Bullet, 10 seeds, T_max = 60 s, two planner threads per run and one run at a time on 2 cores,
  plans executed 20 times in both engines; stopped after seed 7 of 10 when the time available ran
  out (seed-major order: 7 seeds per configuration).
runs: [../runs/scenario1.yaml, ../runs/scenario2.yaml, ../runs/scenario3.yaml, ../runs/real_robot.yaml]
engines: [ode, bullet]
planners: [krrt]
seeds: 10
time_limit: 60
set: {threads: 2, bias: 0.3, robustness_threshold: 0.6, path_confidence: 1, predicted_candidates: 0, arrangement_bias: 0, approach_clearance: 0}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: path
