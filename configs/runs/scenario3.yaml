# Plan in configs/scenes/scenario3.yaml with KRRT on ODE.
scene: ../scenes/scenario3.yaml
engine: ode                      # ode | bullet
physics: {time_step: 0.005, solver_iterations: 50, max_speed: 50}
knowledge: {ontology: ../knowledge/kpmp.owl, rules: ../knowledge/reasoning.pl}
goal: {position_tolerance: 0.02, orientation_tolerance: 0.35, uncertainty_sigmas: 2}
validity: {contact_velocity_threshold: 0.3, target_move_tolerance: 0.01, fall_height: 0.02,
          joint_limit_margin: 0, self_clearance: 0}   # rad, m: planning margins (extension; 0 = off, the paper; e.g. 0.02, 0.005)
planner:
  type: krrt                     # krrt | rrt | kpiece | sst | est | pdst (OMPL baselines)
  max_time: 60                   # s, T_max
  max_iterations: 0              # 0 = until max_time
  bias: 0.3                      # B
  robustness_threshold: 0.6      # R_threshold
  confidence_samples: 10         # n
  control_samples: 10            # k
  control_duration: [5, 40]      # propagation steps
  velocity_scale: 0.5            # of the URDF velocity limits
  rotation_weight: 0.2           # m per rad
  steered_controls: 1            # of the k, steered towards p_rand (extension; 0 = the paper)
  goal_steered_controls: 1       # of the k, steered towards R_goal (extension; 0 = the paper)
  goal_bias: 0                   # probability of p_rand in R_goal (extension; 0 = the paper)
  push_bias: 0.4                 # probability of p_rand = a push pose (extension; 0 = the paper)
  arrangement_bias: 0.6          # probability of E_near from one object arrangement (extension; 0 = the paper)
  approach_clearance: 1          # 1: blocked start: that draw among arrangements with room for the hand (extension; 0 = uniform)
  push_pad_inset: 0              # 1: push contact heights the pads' half height inside the region (extension; 0 = anywhere in it)
  validation_trials: 0           # open-loop replays a goal path must pass (extension; 0 = the paper)
  validation_success: 0.5        # fraction of those replays that must succeed
  path_confidence: 0             # 1: trials carried along the path, c = survivors / n (0 = the paper)
  predicted_candidates: 1        # 1: the k controls propagated nearest-predicted first until one is valid (0 = the paper: all k)
  seed: 1
  threads: 2
