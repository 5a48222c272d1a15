# planner_table_r06.yaml with the code of session 9: the confidence trials of free motions are
# settled in 5 steps and an edge's trials stop once it is rejected (planner/README.md; the same
# trees at equal iterations, fewer physics steps, so more iterations within T_max), and
# execution draws a start again where an uncertain object penetrates another body. Every
# shipped scene, ODE and Bullet, 10 seeds, T_max = 60 s, B = 0.3, two planner threads and one
# run at a time on 2 cores, each solved plan executed 20 times in both engines.
#
#   kpmp bench configs/bench/planner_table_settled.yaml --out bench/results/planner_table_settled --jobs 1
name: planner-table-settled
description: >-
  KRRT with the defaults (R_threshold 0.6, B 0.3, per-edge trials, predicted candidates, goal
  steering at R_goal's centre, settled free-motion trials) on every shipped scene, ODE and
  Bullet, 10 seeds, T_max = 60 s, two planner threads per run, one run at a time on 2 cores,
  plans executed 20 times in both engines.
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
