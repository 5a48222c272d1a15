# target very close to the base (x = 0.30), a can beside it; small uncertainty
name: near_base
robot:
  urdf: ../../robots/kuka_lwr_gripper.urdf
  base_pose: {xyz: [0, 0, 0.4], rpy: [0, 0, 0]}
  end_effector: gripper_tcp
  initial_joints: [0.0, 0.1, 0.0, 1.9, 0.0, -0.6, 0.0]
  gripper_opening: 0.10
  friction: 0.8
table: {size: [1.0, 1.2, 0.04], pose: {xyz: [0.65, 0, 0.38]}, friction: 0.5}
objects:
  - {name: target, role: target, shape: {type: cylinder, radius: 0.025, length: 0.15},
     pose: {xyz: [0.30, 0.0, 0.475]}, mass: 0.2, friction: 0.6}
  - {name: can, role: manipulatable, shape: {type: cylinder, radius: 0.03, length: 0.12},
     pose: {xyz: [0.30, 0.12, 0.46]}, mass: 0.15, friction: 0.4}
uncertainty: {position_sigma: 0.003, yaw_sigma: 0.01}
