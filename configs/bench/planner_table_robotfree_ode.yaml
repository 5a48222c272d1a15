# An experiment, not adopted (session 20): the planner table's ODE half with the robot's pairs left
# out of the separated draws, so a trial start with an uncertain object inside the robot is kept
# as drawn and the solver pushes it out at the first step; draws into other objects and fixed
# bodies are drawn again. The binary was session 20's working tree with that one line in
# SeparatedDraw::overlaps, not committed (`continue` on a pair with a BodyRole::Robot body, after
# the table's; bench/README.md, "Draws into the robot"). Protocol as the earlier tables (every cell: 10 seeds, T_max = 60 s,
# R = 0.3 / 0.6 / 0.9, two planner threads, one run at a time on 2 cores, plans executed 20
# times in both engines). Its Bullet half was not recorded.
#
#   kpmp bench configs/bench/planner_table_robotfree_ode.yaml --out bench/results/planner_table_robotfree_ode --jobs 1
#   python3 bench/planner_table.py bench/results/planner_table_robotfree_ode/results.csv
name: planner-table-robotfree-ode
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
