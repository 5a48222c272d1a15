# Run file for tests/data/rules/shell_child.pl (tests/knowledge/CMakeLists.txt).
scene: ../../../configs/scenes/scenario1.yaml
engine: ode
knowledge: {ontology: ../../../configs/knowledge/kpmp.owl, rules: shell_child.pl}
planner: {type: krrt, max_time: 60, bias: 0.3, robustness_threshold: 0.6, confidence_samples: 10,
          control_samples: 10, control_duration: [5, 40], seed: 1, threads: 2}
