scene: scene.yaml
engine: ode
knowledge: {ontology: ../../../configs/knowledge/kpmp.owl, rules: ../../../configs/knowledge/reasoning.pl}
planner: {type: krrt, max_time: 10, threads: 1}
