# An experiment, not adopted (session 20): the planner table's ODE half with draws into the robot
# pushed out instead of drawn again. A trial start that planning draws from U_E with an uncertain
# object inside a robot body had the object moved out of it in x and y along the contact normal,
# to the depth the region's centre had (as the motion so far would have pushed it); draws into
# other objects and fixed bodies were drawn again as before. The binary was session 20's working
# tree with SeparatedDraw::pushOut, not committed: apply bench/results/planner_table_pushout_ode/
# pushout.patch to commit e8b0567 to record it again (bench/README.md, "Draws into the robot").
# Protocol as the earlier tables (every cell: 10 seeds, T_max = 60 s,
# R = 0.3 / 0.6 / 0.9, two planner threads, one run at a time on 2 cores, plans executed 20
# times in both engines). The other half: planner_table_pushout_bullet.yaml.
#
#   kpmp bench configs/bench/planner_table_pushout_ode.yaml --out bench/results/planner_table_pushout_ode --jobs 1
#   python3 bench/planner_table.py bench/results/planner_table_pushout_{ode,bullet}/results.csv
name: planner-table-pushout-ode
description: >-
  KRRT with the defaults (B 0.3, per-edge trials, predicted candidates, goal steering at
  R_goal's centre, settled free-motion trials, arrangement_bias 0.6 with its approach
  clearance, separated draws) at R_threshold 0.3, 0.6 and 0.9 on every shipped scene in ODE,
  10 seeds, T_max = 60 s, two planner threads per run, one run at a time on 2 cores, plans
  executed 20 times in both engines and judged by the task and by every rule.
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
