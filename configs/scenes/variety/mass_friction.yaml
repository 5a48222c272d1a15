# a heavy high-friction box and a light slippery box both in front; larger yaw sigma
name: mass_friction
robot:
  urdf: ../../robots/kuka_lwr_gripper.urdf
  base_pose: {xyz: [0, 0, 0.4], rpy: [0, 0, 0]}
  end_effector: gripper_tcp
  initial_joints: [0.0, 0.1, 0.0, 1.9, 0.0, -0.6, 0.0]
  gripper_opening: 0.10
  friction: 0.8
table: {size: [1.0, 1.2, 0.04], pose: {xyz: [0.65, 0, 0.38]}, friction: 0.3}
objects:
  - {name: target, role: target, shape: {type: cylinder, radius: 0.025, length: 0.15},
     pose: {xyz: [0.72, 0.0, 0.475]}, mass: 0.2, friction: 0.6}
  - {name: heavy, role: manipulatable, shape: {type: box, size: [0.06, 0.08, 0.10]},
     pose: {xyz: [0.57, 0.05, 0.45]}, mass: 2.0, friction: 0.9}
  - {name: light, role: manipulatable, shape: {type: box, size: [0.05, 0.06, 0.08]},
     pose: {xyz: [0.58, -0.06, 0.44]}, mass: 0.02, friction: 0.1}
uncertainty: {position_sigma: 0.008, yaw_sigma: 0.15}
