# 30 more seeds (11-40) of the planner table's slowest Bullet cell, scenario2 at R_threshold 0.9,
# with the defaults and the table's protocol; seeds 1-10 are planner_table_ordered_bullet.yaml's rows.
#
#   kpmp bench configs/bench/scenario2_r09_seeds11_40_bullet.yaml --out bench/results/scenario2_r09_seeds11_40_bullet --jobs 1
name: scenario2-r09-seeds11-40-bullet
description: >-
  The planner table's scenario2 cell at R_threshold 0.9 in Bullet (the defaults, the protocol of
  planner_table_ordered_bullet.yaml: T_max 60 s, two planner threads, one run at a time on 2 cores,
  plans executed 20 times in both engines) over 30 more seeds, 11-40.
runs: [../runs/scenario2.yaml]
engines: [bullet]
planners: [krrt]
seeds: [11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40]
time_limit: 60
set: {threads: 2, bias: 0.3, path_confidence: 0, predicted_candidates: 1, robustness_threshold: 0.9}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: robustness
    vary: {robustness_threshold: [0.9]}
