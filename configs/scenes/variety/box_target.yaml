# box-shaped target turned 0.4 rad, a wide low box in front that must be pushed sideways, fixed wall on +y
name: box_target
robot:
  urdf: ../../robots/kuka_lwr_gripper.urdf
  base_pose: {xyz: [0, 0, 0.4], rpy: [0, 0, 0]}
  end_effector: gripper_tcp
  initial_joints: [0.0, 0.1, 0.0, 1.9, 0.0, -0.6, 0.0]
  gripper_opening: 0.10
  friction: 0.8
table: {size: [1.0, 1.2, 0.04], pose: {xyz: [0.65, 0, 0.38]}, friction: 0.5}
objects:
  - {name: target, role: target, shape: {type: box, size: [0.05, 0.05, 0.12]},
     pose: {xyz: [0.70, 0.0, 0.46], rpy: [0, 0, 0.4]}, mass: 0.25, friction: 0.6}
  - {name: blocker, role: manipulatable, shape: {type: box, size: [0.08, 0.16, 0.08]},
     pose: {xyz: [0.56, 0.0, 0.44]}, mass: 0.4, friction: 0.5}
  - {name: wall, role: fixed, shape: {type: box, size: [0.20, 0.04, 0.20]},
     pose: {xyz: [0.62, 0.12, 0.50]}, friction: 0.5}
uncertainty: {position_sigma: 0.01, yaw_sigma: 0.05}
