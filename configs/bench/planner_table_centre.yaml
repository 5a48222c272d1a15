# The planner issue's table with the current planner: R_goal-steered controls aim at R_goal's
# centre (planner/goal_region.h GoalRegion::centre, k sigma / 2 past the target centre) rather
# than at the target centre, the control search in predicted order (planner.predicted_candidates:
# 1). Every shipped scene, ODE and Bullet, 10 seeds, T_max = 60 s, R_threshold 0.3 / 0.6 / 0.9 at
# B = 0.3, two planner threads and one run at a time on 2 cores, each solved plan executed 20
# times in both engines.
#
#   kpmp bench configs/bench/planner_table_centre.yaml --out bench/results/planner_table_centre --jobs 1
name: planner-table-centre
description: >-
  KRRT (B 0.3, per-edge trials, control search in predicted order, goal steering at R_goal's
  centre) at R_threshold 0.3, 0.6 and 0.9 on every shipped scene, ODE and Bullet, 10 seeds,
  T_max = 60 s, two planner threads per run and one run at a time on 2 cores, plans executed 20
  times in both engines.
runs: [../runs/scenario1.yaml, ../runs/scenario2.yaml, ../runs/scenario3.yaml, ../runs/real_robot.yaml]
engines: [ode, bullet]
planners: [krrt]
seeds: 10
time_limit: 60
set: {threads: 2, bias: 0.3, path_confidence: 0, predicted_candidates: 1, arrangement_bias: 0, approach_clearance: 0}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: robustness
    vary: {robustness_threshold: [0.3, 0.6, 0.9]}
