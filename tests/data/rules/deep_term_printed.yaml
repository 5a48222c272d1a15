# Run file for tests/data/rules/deep_term_printed.pl (tests/knowledge/CMakeLists.txt).
scene: ../../../configs/scenes/scenario1.yaml
engine: ode
knowledge: {ontology: ../../../configs/knowledge/kpmp.owl, rules: deep_term_printed.pl}
planner: {type: krrt, max_time: 60, bias: 0.3, robustness_threshold: 0.6, confidence_samples: 10,
          control_samples: 10, control_duration: [5, 40], seed: 1, threads: 2}
