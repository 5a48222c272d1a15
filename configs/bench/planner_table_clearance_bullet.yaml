# The planner table's scenario2 and scenario3 rows, Bullet half, re-recorded with the approach
# clearance of KRRT's arrangement_bias (session 17, planner/README.md): when the start
# arrangement leaves no room for the hand at R_goal, E_near is drawn among the arrangements that
# do. scenario1 and real_robot start open and plan bit for bit as before, so their rows stay
# those of planner_table_arrangement_bullet.yaml. Protocol as there (every cell: 10 seeds,
# T_max = 60 s, R = 0.3 / 0.6 / 0.9, two planner threads, one run at a time on 2 cores, plans
# executed 20 times in both engines). The other half: planner_table_clearance_ode.yaml.
#
#   kpmp bench configs/bench/planner_table_clearance_bullet.yaml --out bench/results/planner_table_clearance_bullet --jobs 1
#   python3 bench/planner_table.py bench/results/planner_table_arrangement_{ode,bullet}/results.csv bench/results/planner_table_clearance_{ode,bullet}/results.csv
name: planner-table-clearance-bullet
description: >-
  KRRT with the defaults (B 0.3, per-edge trials, predicted candidates, goal steering at
  R_goal's centre, settled free-motion trials) at R_threshold 0.3, 0.6 and 0.9 on scenario2 and
  scenario3 in Bullet, with arrangement_bias 0.6 and its approach clearance, 10 seeds, T_max = 60 s, two planner threads per run, one run at a time on 2
  cores, plans executed 20 times in both engines and judged by the task and by every rule.
runs: [../runs/scenario2.yaml, ../runs/scenario3.yaml]
engines: [bullet]
planners: [krrt]
seeds: 10
time_limit: 60
set: {threads: 2, bias: 0.3, path_confidence: 0, predicted_candidates: 1}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: robustness
    vary: {robustness_threshold: [0.6, 0.3, 0.9]}
