# The planner table's Bullet half with 20 Gauss-Seidel sweeps per step instead of the run files'
# 50 (physics.solver_iterations; ODE's direct solver ignores it). Everything else as
# planner_table_ordered_bullet.yaml (every cell: 10 seeds, T_max = 60 s, R = 0.3 / 0.6 / 0.9, two
# planner threads, one run at a time on 2 cores, plans executed 20 times in both engines; the
# Bullet executions with the plan's 20 sweeps). Session 25: does a cheaper Bullet step buy
# planning time without losing the plans' agreement with ODE?
#
#   kpmp bench configs/bench/planner_table_solver20_bullet.yaml --out bench/results/planner_table_solver20_bullet --jobs 1
#   python3 bench/compare_tables.py bench/results/planner_table_ordered_bullet/results.csv bench/results/planner_table_solver20_bullet/results.csv
name: planner-table-solver20-bullet
description: >-
  KRRT with the defaults at R_threshold 0.3, 0.6 and 0.9 on every shipped scene in Bullet with
  solver_iterations 20, 10 seeds, T_max = 60 s, two planner threads per run, one run at a time
  on 2 cores, plans executed 20 times in both engines and judged by the task and by every rule.
runs: [../runs/scenario1.yaml, ../runs/scenario2.yaml, ../runs/scenario3.yaml, ../runs/real_robot.yaml]
engines: [bullet]
planners: [krrt]
seeds: 10
time_limit: 60
set: {threads: 2, bias: 0.3, path_confidence: 0, predicted_candidates: 1, solver_iterations: 20}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: robustness
    vary: {robustness_threshold: [0.6, 0.3, 0.9]}
