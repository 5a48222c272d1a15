# Bad input for kpmp check: a goal position tolerance of 10 m.
# Expected: an error at line 6, key goal.position_tolerance.
scene: ../../../configs/scenes/scenario1.yaml
engine: ode
physics: {time_step: 0.005}
goal: {position_tolerance: 10}
knowledge: {ontology: ../../../configs/knowledge/kpmp.owl, rules: ../../../configs/knowledge/reasoning.pl}
planner:
  type: krrt
  max_time: 60
  bias: 0.3
  robustness_threshold: 0.6
  confidence_samples: 10
  control_samples: 10
  control_duration: [5, 40]
  seed: 1
  threads: 2
