# Bad input for kpmp check: a fall height of 1000 m: no object could ever fall.
# Expected: an error at line 6, key validity.fall_height.
scene: ../../../configs/scenes/scenario1.yaml
engine: ode
physics: {time_step: 0.005}
validity: {fall_height: 1000}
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
