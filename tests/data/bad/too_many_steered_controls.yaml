# Bad input for kpmp check: more steered controls than control samples (4 + 7 > 10).
# Expected: an error at line 16, key planner.goal_steered_controls.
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
  steered_controls: 4
  goal_steered_controls: 7
  seed: 1
  threads: 2
