# The planner table, Bullet half, with planner.coast_horizon 2 s (session 27): a chosen control
# whose end state has an object still moving is coasted 2 s with the arm stopped, and refused if
# an object then falls, touches the target or moves it (planner/krrt.h KrrtSettings::coastSteps).
# Everything else as planner_table_poststep_bullet.yaml, with session 27's dead ends. The other
# half: planner_table_coast_ode.yaml.
#
#   kpmp bench configs/bench/planner_table_coast_bullet.yaml --out bench/results/planner_table_coast_bullet --jobs 1
#   python3 bench/planner_table.py bench/results/planner_table_coast_{ode,bullet}/results.csv
name: planner-table-coast-bullet
description: >-
  KRRT with the defaults (B 0.3, per-edge trials, predicted candidates, goal steering at
  R_goal's centre, settled free-motion trials, arrangement_bias 0.6 with its approach
  clearance, separated draws, the ordered search, contacts of the state a step leaves, dead ends, coast_horizon 2 s) at
  R_threshold 0.3, 0.6 and 0.9 on every shipped scene in Bullet, 10 seeds, T_max = 60 s, two planner
  threads per run, one run at a time on 2 cores, plans executed 20 times in both engines and
  judged by the task and by every rule.
runs: [../runs/scenario1.yaml, ../runs/scenario2.yaml, ../runs/scenario3.yaml, ../runs/real_robot.yaml]
engines: [bullet]
planners: [krrt]
seeds: 10
time_limit: 60
set: {threads: 2, bias: 0.3, path_confidence: 0, predicted_candidates: 1, coast_horizon: 2}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: robustness
    vary: {robustness_threshold: [0.6, 0.3, 0.9]}
