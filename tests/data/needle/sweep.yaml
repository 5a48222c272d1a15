name: needle
runs: [run.yaml]
engines: [ode, bullet]
planners: [krrt]
seeds: 1
time_limit: 10
set: {threads: 1, max_iterations: 30}
execution: {trials: 2}
experiments:
  - name: both
    vary: {bias: [0.3]}
