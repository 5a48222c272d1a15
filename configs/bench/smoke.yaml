# paper.yaml's shape at toy size, so CI exercises the whole benchmark path (plan, execute in both
# engines, CSV, OMPL logs, database, plots) in about a minute on 2 cores:
#
#   kpmp bench configs/bench/smoke.yaml --out /tmp/smoke --jobs 2
#
# Budgets are iterations as well as seconds, so the results do not depend on machine speed
# (unless the time limit is hit first).
name: smoke
runs: [../runs/scenario1.yaml]
engines: [ode, bullet]
planners: [krrt]
seeds: 1
time_limit: 10
set: {threads: 1, max_iterations: 60, confidence_samples: 4, control_samples: 4}
execution: {trials: 3, engines: [ode, bullet]}
experiments:
  - name: bias
    vary: {bias: [0.3, 1]}
    execution: {trials: 0}
  - name: robustness
    set: {bias: 0.3}
    vary: {robustness_threshold: [0.3, 0.9]}
  - name: baselines
    planners: [rrt]
  # One run with the default budget-sized search, so CI also covers executing a solved plan in
  # both engines (seed 9 solves scenario1 in ODE in 871 iterations, session 19's planner table;
  # smoke_check.cmake fails if it stops solving).
  - name: execution
    engines: [ode]
    seeds: [9]
    time_limit: 60
    set: {max_iterations: 1500, confidence_samples: 10, control_samples: 10, bias: 0.3,
          robustness_threshold: 0.6}
