# planner_table.yaml with path confidence on (planner.path_confidence: 1: the n trials are carried
# along the path, so c estimates the plan's execution success): every shipped scene in both
# engines, 10 seeds, T_max = 60 s, R_threshold = 0.6, each solved plan executed 20 times in both
# engines. bench/results/planner_table_path was recorded with one run at a time (one planner
# thread) while another sweep used the other core, in two parts (41 runs, then --resume).
#
#   kpmp bench configs/bench/planner_table_path.yaml --out bench/results/planner_table_path --jobs 2
name: planner-table-path
description: >-
  KRRT with path confidence on every shipped scene, ODE and Bullet, 10 seeds, T_max = 60 s,
  R_threshold 0.6, B = 0.3, n = 10, plans executed 20 times in both engines (one planner thread
  per run, one run at a time, beside another sweep on the other core).
runs: [../runs/scenario1.yaml, ../runs/scenario2.yaml, ../runs/scenario3.yaml, ../runs/real_robot.yaml]
engines: [ode, bullet]
planners: [krrt]
seeds: 10
time_limit: 60
set: {threads: 1, bias: 0.3, confidence_samples: 10, path_confidence: 1, predicted_candidates: 0, arrangement_bias: 0, approach_clearance: 0}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: path
    vary: {robustness_threshold: [0.6]}
