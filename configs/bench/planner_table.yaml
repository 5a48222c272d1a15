# The planner issue's measurement: every shipped scene in both engines, 10 seeds, T_max = 60 s,
# R_threshold in {0.3, 0.6, 0.9}, each solved plan executed 20 times under the scene's pose
# uncertainty in both engines (the transfer matrix comes with it). One planner thread per run and
# two runs at a time, i.e. the 2-core machine's throughput.
#
#   kpmp bench configs/bench/planner_table.yaml --out bench/results/planner_table --jobs 2
name: planner-table
description: >-
  KRRT on every shipped scene, ODE and Bullet, 10 seeds, T_max = 60 s, R_threshold 0.3 / 0.6 /
  0.9 at B = 0.3, plans executed 20 times in both engines (one planner thread per run, two runs
  in parallel on 2 cores).
runs: [../runs/scenario1.yaml, ../runs/scenario2.yaml, ../runs/scenario3.yaml, ../runs/real_robot.yaml]
engines: [ode, bullet]
planners: [krrt]
seeds: 10
time_limit: 60
set: {threads: 1, bias: 0.3, path_confidence: 0, predicted_candidates: 0, arrangement_bias: 0, approach_clearance: 0}   # the paper's Alg. 2: per-edge trials
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: robustness
    vary: {robustness_threshold: [0.3, 0.6, 0.9]}
