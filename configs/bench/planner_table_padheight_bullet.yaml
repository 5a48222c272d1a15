# The planner table, Bullet half, re-recorded with session 24's push contact heights: the push
# sampler draws each contact height the finger pads' half height inside its manipulation region
# (PushPoseSampler, GoalRegion::fingerHalfHeight), so the pads above and below the TCP touch the
# object within the region, not just the TCP. Everything else as planner_table_ordered_bullet.yaml
# (every cell: 10 seeds, T_max = 60 s, R = 0.3 / 0.6 / 0.9, two planner threads, one run at a
# time on 2 cores, plans executed 20 times in both engines). The other half:
# planner_table_padheight_ode.yaml.
#
#   kpmp bench configs/bench/planner_table_padheight_bullet.yaml --out bench/results/planner_table_padheight_bullet --jobs 1
#   python3 bench/planner_table.py bench/results/planner_table_padheight_{ode,bullet}/results.csv
name: planner-table-padheight-bullet
description: >-
  KRRT with the defaults (B 0.3, per-edge trials, predicted candidates, goal steering at
  R_goal's centre, settled free-motion trials, arrangement_bias 0.6 with its approach
  clearance, separated draws, the ordered search, push contact heights inside the region by
  the pads' half height) at R_threshold 0.3, 0.6 and 0.9 on every shipped scene in Bullet,
  10 seeds, T_max = 60 s, two planner threads per run, one run at a time on 2 cores, plans
  executed 20 times in both engines and judged by the task and by every rule.
runs: [../runs/scenario1.yaml, ../runs/scenario2.yaml, ../runs/scenario3.yaml, ../runs/real_robot.yaml]
engines: [bullet]
planners: [krrt]
seeds: 10
time_limit: 60
set: {threads: 2, bias: 0.3, path_confidence: 0, predicted_candidates: 1, push_pad_inset: 1}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: robustness
    vary: {robustness_threshold: [0.6, 0.3, 0.9]}
