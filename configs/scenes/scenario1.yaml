# Scenario 1 (paper Fig. 4b): a single blocker in front of the target.
#
# What makes it hard: the green target cylinder stands 0.72 m in front of the robot with a red
# fixed wall right beside it (+y). The blue box stands 0.15 m in front of the target, exactly
# where the gripper body must be when the fingers straddle the target, so no collision-free path
# to a pre-grasp pose exists. The box may be pushed, but only sideways towards -y: pushed forward
# it hits the target, pushed to +y it hits the wall, pushed too fast it may topple or slide off.
#
# Conventions of every shipped scene: table top at z = 0.40 m; robot base on that plane at the
# table's near edge; objects rest exactly on the table top (centre z = 0.40 + half height).
name: scenario1
robot:
  urdf: ../robots/kuka_lwr_gripper.urdf
  base_pose: {xyz: [0, 0, 0.4], rpy: [0, 0, 0]}
  end_effector: gripper_tcp
  initial_joints: [0.0, 0.1, 0.0, 1.9, 0.0, -0.6, 0.0]   # rad; hand raised, clear of everything
  gripper_opening: 0.10                                   # m between the fingers
  friction: 0.8
table: {size: [1.0, 1.2, 0.04], pose: {xyz: [0.65, 0, 0.38]}, friction: 0.5}
objects:
  - {name: target, role: target, shape: {type: cylinder, radius: 0.025, length: 0.15},
     pose: {xyz: [0.72, 0.0, 0.475]}, mass: 0.2, friction: 0.6}
  - {name: blocker, role: manipulatable, shape: {type: box, size: [0.06, 0.12, 0.10]},
     pose: {xyz: [0.57, 0.0, 0.45]}, mass: 0.3, friction: 0.5}
  - {name: wall, role: fixed, shape: {type: box, size: [0.12, 0.04, 0.20]},
     pose: {xyz: [0.72, 0.11, 0.50]}, friction: 0.5}
uncertainty: {position_sigma: 0.01, yaw_sigma: 0.05}
