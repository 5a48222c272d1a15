# The R = 0.3 / 0.6 / 0.9 table with the code of session 10: planning as in
# planner_table_settled.yaml (the same plans at equal iterations); every execution is judged both
# ways, by the task's failures (kpmp execute's default: exec_E_task_* columns) and by every
# planning rule (exec_E_successes / exec_E_failures, the only judge of the earlier tables). Every
# shipped scene, ODE and Bullet, 10 seeds, T_max = 60 s, B = 0.3, two planner threads and one
# run at a time on 2 cores, each solved plan executed 20 times in both engines.
#
#   kpmp bench configs/bench/planner_table_task.yaml --out bench/results/planner_table_task --jobs 1
name: planner-table-task
description: >-
  KRRT with the defaults (B 0.3, per-edge trials, predicted candidates, goal steering at
  R_goal's centre, settled free-motion trials) at R_threshold 0.3, 0.6 and 0.9 on every shipped
  scene, ODE and Bullet, 10 seeds, T_max = 60 s, two planner threads per run, one run at a time
  on 2 cores, plans executed 20 times in both engines and judged by the task and by every rule.
runs: [../runs/scenario1.yaml, ../runs/scenario2.yaml, ../runs/scenario3.yaml, ../runs/real_robot.yaml]
engines: [ode, bullet]
planners: [krrt]
seeds: 10
time_limit: 60
set: {threads: 2, bias: 0.3, path_confidence: 0, predicted_candidates: 1, arrangement_bias: 0, approach_clearance: 0}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: robustness
    vary: {robustness_threshold: [0.6, 0.3, 0.9]}
