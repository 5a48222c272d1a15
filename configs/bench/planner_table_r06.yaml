# The planner issue's table at the default R_threshold = 0.6 with the code of session 7: Bullet
# round shapes with rolling resistance (engines/bullet), everything else as in
# planner_table_centre.yaml (whose R = 0.6 rows it replaces; ODE planning is unchanged, so its
# ODE rows are a check that the recorded table reproduces). Every shipped scene, ODE and Bullet,
# 10 seeds, T_max = 60 s, B = 0.3, two planner threads and one run at a time on 2 cores, each
# solved plan executed 20 times in both engines, with failure reasons.
#
#   kpmp bench configs/bench/planner_table_r06.yaml --out bench/results/planner_table_r06 --jobs 1
name: planner-table-r06
description: >-
  KRRT with the defaults (R_threshold 0.6, B 0.3, per-edge trials, predicted candidates, goal
  steering at R_goal's centre) on every shipped scene, ODE and Bullet, 10 seeds, T_max = 60 s,
  two planner threads per run, one run at a time on 2 cores, plans executed 20 times in both engines.
runs: [../runs/scenario1.yaml, ../runs/scenario2.yaml, ../runs/scenario3.yaml, ../runs/real_robot.yaml]
engines: [ode, bullet]
planners: [krrt]
seeds: 10
time_limit: 60
set: {threads: 2, bias: 0.3, robustness_threshold: 0.6, path_confidence: 0, predicted_candidates: 1, arrangement_bias: 0, approach_clearance: 0}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: robustness
    vary: {robustness_threshold: [0.6]}
