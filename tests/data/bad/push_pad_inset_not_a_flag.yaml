# Bad input for kpmp check: push pad inset 2, not 0 or 1.
# Expected: an error at line 15, key planner.push_pad_inset.
scene: ../../../configs/scenes/scenario1.yaml
engine: ode
physics: {time_step: 0.005}
knowledge: {ontology: ../../../configs/knowledge/kpmp.owl, rules: ../../../configs/knowledge/reasoning.pl}
planner:
  type: krrt
  max_time: 60
  bias: 0.3
  robustness_threshold: 0.6
  confidence_samples: 10
  control_samples: 10
  control_duration: [5, 40]
  push_pad_inset: 2
  seed: 1
  threads: 2
