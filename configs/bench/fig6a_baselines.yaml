# The two parts of paper.yaml that bench/results/planner_table does not cover (it has Fig. 6b at
# T_max = 60 s): Fig. 6a (planning success vs bias B, push sampling off) and the baselines beside
# KRRT, on scenes 1-3 in both engines. T_max = 30 s instead of the paper's 400 s, one planner
# thread and one run at a time; runs are seed-major, so a sweep stopped when time runs out has
# the same number of seeds (+-1) for every configuration (bench/results/fig6a_baselines/summary.md
# says how many).
#
#   kpmp bench configs/bench/fig6a_baselines.yaml --out bench/results/fig6a_baselines --jobs 1
name: fig6a-baselines
description: >-
  Fig. 6a (planning success vs B, push_bias 0) and the baselines (OMPL control RRT, KPIECE1, SST
  with the knowledge-based validity checker, their plans executed 20 times in both engines) on
  scenes 1-3, ODE and Bullet, T_max = 30 s, one planner thread, one run at a time; stopped after
  seed 7 of 20 when the time available ran out (seed-major order: 7 seeds per configuration).
runs: [../runs/scenario1.yaml, ../runs/scenario2.yaml, ../runs/scenario3.yaml]
engines: [ode, bullet]
planners: [krrt]
seeds: 20
time_limit: 30
set: {threads: 1, path_confidence: 0, predicted_candidates: 0, arrangement_bias: 0, approach_clearance: 0}   # the paper's Alg. 2: per-edge trials
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: bias
    set: {push_bias: 0}         # B alone decides where p_rand lies (push sampling off)
    vary: {bias: [0, 0.1, 0.25, 0.3, 0.5, 0.75, 1]}
    execution: {trials: 0}
  - name: baselines
    set: {bias: 0.3}
    planners: [rrt, kpiece, sst]
