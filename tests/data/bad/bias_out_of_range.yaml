# Bad input for kpmp check: bias B = 1.5, outside [0, 1].
# Expected: an error at line 10, key planner.bias.
scene: ../../../configs/scenes/scenario1.yaml
engine: ode
physics: {time_step: 0.005}
knowledge: {ontology: ../../../configs/knowledge/kpmp.owl, rules: ../../../configs/knowledge/reasoning.pl}
planner:
  type: krrt
  max_time: 60
  bias: 1.5
  robustness_threshold: 0.6
  confidence_samples: 10
  control_samples: 10
  control_duration: [5, 40]
  seed: 1
  threads: 2
