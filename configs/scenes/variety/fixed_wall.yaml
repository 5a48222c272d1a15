# fixed wall in front-left of the target: approach only from the right, diagonally
name: fixed_wall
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
     pose: {xyz: [0.72, 0.0, 0.475]}, mass: 0.2, friction: 0.6}
  - {name: wall, role: fixed, shape: {type: box, size: [0.03, 0.24, 0.22]},
     pose: {xyz: [0.58, 0.10, 0.51]}, friction: 0.5}
uncertainty: {position_sigma: 0.01, yaw_sigma: 0.05}
