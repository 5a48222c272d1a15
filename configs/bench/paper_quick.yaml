# paper.yaml cut to what one 2-core machine does in under half an hour (bench/results/ was made
# with it): scenario1 only, T_max = 30 s instead of 400 s, and the sweep stopped when the time
# available ran out (runs are seed-major, so every configuration has the same number of seeds,
# +-1). Everything else is the paper's protocol: both engines, the bias and threshold values,
# 20 executions per plan in both engines, the baselines.
#
#   kpmp bench configs/bench/paper_quick.yaml --out bench/results --jobs 2
name: paper-quick
description: >-
  Reduced from configs/bench/paper.yaml for one session on a 2-core machine: scenario1 only,
  T_max = 30 s instead of 400 s, and the sweep was stopped when the time available ran out
  (seed-major order: every configuration has the same number of seeds, +-1). Scenes, engines,
  bias and threshold values, 20 executions per plan in both engines and the baselines follow the
  paper's protocol.
runs: [../runs/scenario1.yaml]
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
  - name: robustness
    set: {bias: 0.3}
    vary: {robustness_threshold: [0.3, 0.6, 0.9]}
  - name: baselines
    planners: [rrt, kpiece, sst]
