# The real robot's scene (paper Fig. 7): grasp a yellow cylinder standing behind a white box.
#
# What makes it hard: the white box (16 cm wide, 12 cm high, slightly turned) stands right in
# front of the yellow cylinder, so close that at any pre-grasp pose reached straight from the
# robot the gripper body would be inside the box: the box must be pushed aside first. The box is
# light and smooth; a careless push slides it far or turns it into the cylinder. There are no
# fixed obstacles, as on the real table, but the measured poses are the least certain of all
# scenes (sigma 12 mm / 0.08 rad, a camera-based estimate).
#
# Conventions as in scenario1.yaml.
name: real_robot
robot:
  urdf: ../robots/kuka_lwr_gripper.urdf
  base_pose: {xyz: [0, 0, 0.4], rpy: [0, 0, 0]}
  end_effector: gripper_tcp
  initial_joints: [0.0, 0.1, 0.0, 1.9, 0.0, -0.6, 0.0]
  gripper_opening: 0.10
  friction: 0.8
table: {size: [1.0, 1.2, 0.04], pose: {xyz: [0.65, 0, 0.38]}, friction: 0.45}
objects:
  - {name: yellow_cylinder, role: target, shape: {type: cylinder, radius: 0.025, length: 0.12},
     pose: {xyz: [0.70, -0.02, 0.46]}, mass: 0.15, friction: 0.6}
  - {name: white_box, role: manipulatable, shape: {type: box, size: [0.08, 0.16, 0.12]},
     pose: {xyz: [0.57, -0.01, 0.46], rpy: [0, 0, 0.1]}, mass: 0.25, friction: 0.4}
uncertainty: {position_sigma: 0.012, yaw_sigma: 0.08}
