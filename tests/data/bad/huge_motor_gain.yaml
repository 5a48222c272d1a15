# Bad input for kpmp check: a motor gain of 1e308 (it overflowed to NaN).
# Expected: an error at line 5, key physics.motor_gain.
scene: ../../../configs/scenes/scenario1.yaml
engine: ode
physics: {time_step: 0.005, motor_gain: 1.0e308}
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
