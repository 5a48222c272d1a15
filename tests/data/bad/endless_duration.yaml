# Bad input for kpmp check: controls of up to 2e6 steps (10000 s of motion each).
# Expected: an error at line 14, key planner.control_duration.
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
  control_duration: [1000000, 2000000]
  seed: 1
  threads: 2
