# The paper's protocol (Sec. 5, Fig. 6) on the three shipped scenarios, in both engines, plus the
# OMPL baselines on the same propagator and validity checker.
#
#   Fig. 6a: KRRT planning success vs bias B, 20 queries per value, T_max = 400 s.
#   Fig. 6b: KRRT with B = 0.3 and R in {0.3, 0.6, 0.9}; every computed plan executed 20 times
#            from perturbed initial poses, in ODE and in Bullet (the 2x2 transfer matrix).
#   Baselines: RRT, KPIECE1 and SST, plans executed like Fig. 6b's.
#
# Full size: 3 scenes x 2 engines x (7 + 3 + 3) configurations x 20 seeds = 1560 runs of up to
# 400 s: days on 2 cores. Runs are ordered seed-major, so stopping early (or --shard on a cluster)
# still covers every configuration with fewer seeds; bench/results/ says how it was cut.
#
#   kpmp bench configs/bench/paper.yaml --out bench/results --jobs 2      # Ctrl-C, then --resume
name: paper
runs: [../runs/scenario1.yaml, ../runs/scenario2.yaml, ../runs/scenario3.yaml]
engines: [ode, bullet]
planners: [krrt]
seeds: 20
time_limit: 400                 # s, T_max of the paper
set: {threads: 1, path_confidence: 0, predicted_candidates: 0, arrangement_bias: 0, approach_clearance: 0}  # one thread per run (parallelism comes from --jobs); Alg. 2 per-edge trials
execution: {trials: 20, engines: [ode, bullet]}
experiments:
  - name: bias                  # Fig. 6a
    set: {push_bias: 0}         # B alone decides where p_rand lies (push sampling off)
    vary: {bias: [0, 0.1, 0.25, 0.3, 0.5, 0.75, 1]}
    execution: {trials: 0}      # planning success only, as in the paper
  - name: robustness            # Fig. 6b and the transfer matrix
    set: {bias: 0.3}
    vary: {robustness_threshold: [0.3, 0.6, 0.9]}
  - name: baselines             # the paper reports ~3% success for its non-reasoning baseline
    planners: [rrt, kpiece, sst]
