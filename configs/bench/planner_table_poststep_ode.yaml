# The planner table, ODE half, re-recorded in session 26 when both engines' step() began to report
# the contacts of the state it leaves: ODE collides at the end of each step (the joints serve the
# next step) and its first step after setState reports the start's contacts too; Bullet runs a
# second collision pass after the step for the pairs it brought together. Before, ODE reported the
# contacts of the poses a step started from and Bullet missed those pairs. The dynamics are
# unchanged to the bit; only what the validity checker sees differs.
# Everything else as planner_table_ordered_ode.yaml (every cell: 10 seeds, T_max = 60 s,
# R = 0.3 / 0.6 / 0.9, two planner threads, one run at a time on 2 cores, plans executed 20 times
# in both engines). The other half: planner_table_poststep_bullet.yaml.
#
#   kpmp bench configs/bench/planner_table_poststep_ode.yaml --out bench/results/planner_table_poststep_ode --jobs 1
#   python3 bench/planner_table.py bench/results/planner_table_poststep_{ode,bullet}/results.csv
name: planner-table-poststep-ode
description: >-
  KRRT with the defaults (B 0.3, per-edge trials, predicted candidates, goal steering at
  R_goal's centre, settled free-motion trials, arrangement_bias 0.6 with its approach
  clearance, separated draws, the ordered search, contacts of the state a step leaves) at
  R_threshold 0.3, 0.6 and 0.9 on every shipped scene in ODE, 10 seeds, T_max = 60 s, two planner
  threads per run, one run at a time on 2 cores, plans executed 20 times in both engines and
  judged by the task and by every rule.
runs: [../runs/scenario1.yaml, ../runs/scenario2.yaml, ../runs/scenario3.yaml, ../runs/real_robot.yaml]
engines: [ode]
planners: [krrt]
seeds: 10
time_limit: 60
set: {threads: 2, bias: 0.3, path_confidence: 0, predicted_candidates: 1}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: robustness
    vary: {robustness_threshold: [0.6, 0.3, 0.9]}
