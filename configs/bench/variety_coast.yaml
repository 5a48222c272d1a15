# The variety suite (variety_poststep.yaml) with planner.coast_horizon 2 s: a chosen control
# whose end state has a moving object is coasted with the arm stopped, and refused if an object
# then falls, touches the target or moves it (planner/krrt.h KrrtSettings::coastSteps).
#
#   kpmp bench configs/bench/variety_coast.yaml --out bench/results/variety_coast --jobs 2
#   python3 bench/planner_table.py bench/results/variety_coast/results.csv
name: variety-coast
description: >-
  KRRT with the defaults at R_threshold 0.6 on the 23 scenes of configs/scenes/variety in ODE
  and Bullet, 2 seeds, T_max = 60 s, one planner thread per run, two runs at a time on 2 cores,
  plans executed 20 times in both engines and judged by the task and by every rule.
runs:
  - ../runs/variety/box_target.yaml
  - ../runs/variety/can_behind.yaml
  - ../runs/variety/clutter.yaml
  - ../runs/variety/corridor.yaml
  - ../runs/variety/edge_right.yaml
  - ../runs/variety/far_left.yaml
  - ../runs/variety/fixed_wall.yaml
  - ../runs/variety/heavy_light.yaml
  - ../runs/variety/high_table.yaml
  - ../runs/variety/low_friction.yaml
  - ../runs/variety/low_table.yaml
  - ../runs/variety/lying_box.yaml
  - ../runs/variety/lying_cyl_blocker.yaml
  - ../runs/variety/lying_target.yaml
  - ../runs/variety/mass_friction.yaml
  - ../runs/variety/near_base.yaml
  - ../runs/variety/rotated_base.yaml
  - ../runs/variety/small_target.yaml
  - ../runs/variety/target_alone.yaml
  - ../runs/variety/target_left.yaml
  - ../runs/variety/two_pushes.yaml
  - ../runs/variety/wall_behind.yaml
  - ../runs/variety/yaw180.yaml
engines: [ode, bullet]
planners: [krrt]
seeds: 2
time_limit: 60
set: {threads: 1, coast_horizon: 2}
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: variety
