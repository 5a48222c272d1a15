# Bad input for kpmp check: engine 'odee' is not compiled in (did you mean 'ode'?).
# Expected: an error at line 4, key engine.
scene: ../../../configs/scenes/scenario1.yaml
engine: odee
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
  seed: 1
  threads: 2
