# A 1 g rod, 2 mm thick and 0.5 m long, lying on the table: ODE keeps it at rest, Bullet blows it
# up at its first steps. A sweep planning it in both engines must be refused before its first run
# (tests/core/cli_check_test.cpp), not record an error row for the Bullet half.
name: needle
robot:
  urdf: ../../../configs/robots/kuka_lwr_gripper.urdf
  base_pose: {xyz: [0, 0, 0.4]}
  end_effector: gripper_tcp
  initial_joints: [0.0, 0.1, 0.0, 1.9, 0.0, -0.6, 0.0]
  gripper_opening: 0.10
  friction: 0.8
table: {size: [1.0, 1.2, 0.04], pose: {xyz: [0.65, 0, 0.38]}, friction: 0.5}
objects:
  - {name: target, role: target, shape: {type: cylinder, radius: 0.025, length: 0.15},
     pose: {xyz: [0.72, 0.0, 0.475]}, mass: 0.2, friction: 0.6}
  - {name: needle, role: manipulatable, shape: {type: box, size: [0.002, 0.5, 0.002]},
     pose: {xyz: [0.57, 0.0, 0.401]}, mass: 0.001, friction: 0.5}
uncertainty: {position_sigma: 0.01, yaw_sigma: 0.05}
