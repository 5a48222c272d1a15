# Scenario 3 (paper Fig. 4d): a tall, thin object that must be pushed low.
#
# What makes it hard: a tall thin blue cylinder (0.20 m high, 4 cm wide, class TallThinObject)
# stands in front of the target, with red fixed walls on both sides of the target. Pushed above
# its centre of mass it topples, and falling forward it hits the target; the reasoner's
# manipulation region for tall thin objects is below the centre of mass, so the planner must
# bring the gripper low, between the walls' front edges, and push the cylinder sideways near its
# base, slowly enough (contact-velocity threshold) that it slides instead of tipping over.
# Known gap (session 8): the validity checker rejects toppling only with validity.tilt_limit set
# (off by default, as in the paper's checks), and without it the shipped plans knock the
# cylinder over (seed 1: 90 deg at the last edge); configs/runs/scenario3_no_topple.yaml sets
# tilt_limit: 0.6 (6/10 seeds solved in ODE, 5/10 in Bullet: bench/results/scenario3_no_topple).
#
# Conventions as in scenario1.yaml (table top z = 0.40, objects resting on it).
name: scenario3
robot:
  urdf: ../robots/kuka_lwr_gripper.urdf
  base_pose: {xyz: [0, 0, 0.4], rpy: [0, 0, 0]}
  end_effector: gripper_tcp
  initial_joints: [0.0, 0.1, 0.0, 1.9, 0.0, -0.6, 0.0]
  gripper_opening: 0.10
  friction: 0.8
table: {size: [1.0, 1.2, 0.04], pose: {xyz: [0.65, 0, 0.38]}, friction: 0.5}
objects:
  - {name: target, role: target, shape: {type: cylinder, radius: 0.025, length: 0.15},
     pose: {xyz: [0.72, 0.0, 0.475]}, mass: 0.2, friction: 0.6}
  - {name: tall_cylinder, role: manipulatable, class: TallThinObject,
     shape: {type: cylinder, radius: 0.02, length: 0.20},
     pose: {xyz: [0.58, 0.0, 0.50]}, mass: 0.15, friction: 0.4}
  - {name: left_wall, role: fixed, shape: {type: box, size: [0.10, 0.04, 0.20]},
     pose: {xyz: [0.73, 0.11, 0.50]}, friction: 0.5}
  - {name: right_wall, role: fixed, shape: {type: box, size: [0.10, 0.04, 0.20]},
     pose: {xyz: [0.73, -0.11, 0.50]}, friction: 0.5}
uncertainty: {position_sigma: 0.01, yaw_sigma: 0.05}
