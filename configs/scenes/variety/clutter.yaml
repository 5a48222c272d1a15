# 8 objects: target with a front box, cans on both sides, a fixed block behind, more clutter around
name: clutter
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
     pose: {xyz: [0.70, 0.0, 0.475]}, mass: 0.2, friction: 0.6}
  - {name: front_box, role: manipulatable, shape: {type: box, size: [0.05, 0.10, 0.10]},
     pose: {xyz: [0.57, 0.0, 0.45]}, mass: 0.25, friction: 0.5}
  - {name: can_left, role: manipulatable, shape: {type: cylinder, radius: 0.03, length: 0.12},
     pose: {xyz: [0.64, 0.15, 0.46]}, mass: 0.15, friction: 0.4}
  - {name: can_right, role: manipulatable, shape: {type: cylinder, radius: 0.03, length: 0.12},
     pose: {xyz: [0.64, -0.15, 0.46]}, mass: 0.15, friction: 0.4}
  - {name: back_block, role: fixed, shape: {type: box, size: [0.06, 0.24, 0.20]},
     pose: {xyz: [0.84, 0.0, 0.50]}, friction: 0.5}
  - {name: small_box, role: manipulatable, shape: {type: box, size: [0.04, 0.04, 0.06]},
     pose: {xyz: [0.48, 0.20, 0.43]}, mass: 0.1, friction: 0.5}
  - {name: ball, role: manipulatable, shape: {type: sphere, radius: 0.025},
     pose: {xyz: [0.46, -0.20, 0.425]}, mass: 0.05, friction: 0.5}
  - {name: bottle, role: manipulatable, shape: {type: cylinder, radius: 0.02, length: 0.20},
     pose: {xyz: [0.78, 0.22, 0.50]}, mass: 0.2, friction: 0.5}
uncertainty: {position_sigma: 0.01, yaw_sigma: 0.05}
