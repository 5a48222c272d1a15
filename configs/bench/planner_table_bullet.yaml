# The Bullet half of planner_table_task.yaml, re-recorded with the Bullet backend of session 12
# (arm motors solved as one block, solver-active contact points reported, 0.1 mm collision
# margins). Everything else as in planner_table_task: every shipped scene, 10 seeds,
# T_max = 60 s, B = 0.3, two planner threads and one run at a time on 2 cores, each solved plan
# executed 20 times in both engines and judged by the task and by every rule. The ODE rows of
# planner_table_task stand (the ODE backend and the planner did not change); their Bullet
# execution columns predate the Bullet changes.
#
#   kpmp bench configs/bench/planner_table_bullet.yaml --out bench/results/planner_table_bullet --jobs 1
#
# Recorded again in session 15, after the arm's motor rows left Bullet's Gauss-Seidel sweeps
# (bench/results/planner_table_bullet_motors, same file, --out that directory).
name: planner-table-bullet
description: >-
  KRRT with the defaults (B 0.3, per-edge trials, predicted candidates, goal steering at
  R_goal's centre, settled free-motion trials) at R_threshold 0.3, 0.6 and 0.9 on every shipped
  scene in Bullet, 10 seeds, T_max = 60 s, two planner threads per run, one run at a time on 2
  cores, plans executed 20 times in both engines and judged by the task and by every rule.
runs: [../runs/scenario1.yaml, ../runs/scenario2.yaml, ../runs/scenario3.yaml, ../runs/real_robot.yaml]
engines: [bullet]
planners: [krrt]
seeds: 10
time_limit: 60
set: {threads: 2, bias: 0.3, path_confidence: 0, predicted_candidates: 1, arrangement_bias: 0, approach_clearance: 0}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: robustness
    vary: {robustness_threshold: [0.6, 0.3, 0.9]}
