# planner_table_predicted.yaml with plan validation (planner.validation_trials: 20,
# validation_success: 0.6): a path reaching R_goal is the solution only if at least 12 of 20
# open-loop replays from U_E_init stay valid and end graspable; otherwise the edge where most
# replays failed, and the nodes below it, leave nearest-neighbour selection and the search goes
# on (planner/README.md). The same scenes, engines, seeds, T_max = 60 s, two planner threads and
# one run at a time on 2 cores, each solved plan executed 20 times in both engines (execution
# draws its own initial states, not the replays').
#
#   kpmp bench configs/bench/planner_table_validated.yaml --out bench/results/planner_table_validated --jobs 1
name: planner-table-validated
description: >-
  KRRT at its defaults with plan validation (20 replays, 60 % to pass) on every shipped scene,
  ODE and Bullet, 10 seeds, T_max = 60 s, two planner threads per run and one run at a time on 2
  cores, plans executed 20 times in both engines.
runs: [../runs/scenario1.yaml, ../runs/scenario2.yaml, ../runs/scenario3.yaml, ../runs/real_robot.yaml]
engines: [ode, bullet]
planners: [krrt]
seeds: 10
time_limit: 60
set: {threads: 2, bias: 0.3, robustness_threshold: 0.6, path_confidence: 0, predicted_candidates: 1, arrangement_bias: 0,
      validation_trials: 20, validation_success: 0.6}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: defaults
