# paper.yaml cut to what a shared 2-core machine does in about an hour (bench/results/ was made
# with it): the same scenes, engines, planners, parameter values and execution protocol, but
# T_max = 30 s instead of 400 s, and the sweep is stopped when time runs out; runs are seed-major,
# so every configuration has the same number of seeds (+-1) at any point. bench/results/summary.md
# states how many seeds were completed.
#
#   kpmp bench configs/bench/paper_2core.yaml --out bench/results --jobs 2
name: paper-2core
description: >-
  Reduced from configs/bench/paper.yaml for a shared 2-core machine: T_max = 30 s instead of
  400 s, and the sweep was stopped when the time available ran out (runs are seed-major, so every
  configuration has the same number of seeds, +-1; see "Runs" below). Everything else (scenes,
  engines, bias and threshold values, 20 executions per plan in both engines, baselines) is the
  paper's protocol.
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
  - name: robustness
    set: {bias: 0.3}
    vary: {robustness_threshold: [0.3, 0.6, 0.9]}
  - name: baselines
    planners: [rrt, kpiece, sst]
