# The planner issue's speed target, "a median under 30 s on 2 cores": the default KRRT (R = 0.6,
# B = 0.3, Alg. 2's per-edge trials) on every shipped scene in both engines, 10 seeds, T_max =
# 60 s, with both cores on one run (two planner threads, one run at a time), each solved plan
# executed 20 times under the scene's pose uncertainty in both engines. planner_table.yaml has
# the three R values with one thread per run.
#
#   kpmp bench configs/bench/planner_table_2threads.yaml --out bench/results/planner_table_2threads --jobs 1
name: planner-table-2threads
description: >-
  KRRT at its defaults (R_threshold 0.6, B 0.3, per-edge trials) on every shipped scene, ODE and
  Bullet, 10 seeds, T_max = 60 s, two planner threads per run and one run at a time on 2 cores,
  plans executed 20 times in both engines.
runs: [../runs/scenario1.yaml, ../runs/scenario2.yaml, ../runs/scenario3.yaml, ../runs/real_robot.yaml]
engines: [ode, bullet]
planners: [krrt]
seeds: 10
time_limit: 60
set: {threads: 2, bias: 0.3, robustness_threshold: 0.6, path_confidence: 0, predicted_candidates: 0, arrangement_bias: 0, approach_clearance: 0}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: defaults
