# Scenario 2 (paper Fig. 4c): several blockers, a fixed obstacle beside the target.
#
# What makes it hard: the front box stands where the gripper body must be at the pre-grasp pose,
# and the clutter around it leaves it nowhere easy to go: pushed to -y it meets the turned side
# box, pushed to +y it scrapes past the can (5 mm of clearance), pushed forward it hits the
# target; a red fixed block stands right beside the target on the -y side, so the gripper must
# come in straight and between them. A push that moves two objects at once multiplies the pose
# uncertainty of both (they are all in the target region), so the confidence index prunes pushes
# whose outcome is sensitive to it.
#
# Conventions as in scenario1.yaml (table top z = 0.40, objects resting on it).
name: scenario2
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
     pose: {xyz: [0.70, 0.04, 0.475]}, mass: 0.2, friction: 0.6}
  - {name: front_box, role: manipulatable, shape: {type: box, size: [0.05, 0.10, 0.10]},
     pose: {xyz: [0.56, 0.05, 0.45]}, mass: 0.25, friction: 0.5}
  - {name: side_box, role: manipulatable, shape: {type: box, size: [0.06, 0.06, 0.12]},
     pose: {xyz: [0.58, -0.08, 0.46], rpy: [0, 0, 0.3]}, mass: 0.3, friction: 0.6}
  - {name: can, role: manipulatable, shape: {type: cylinder, radius: 0.03, length: 0.12},
     pose: {xyz: [0.62, 0.16, 0.46]}, mass: 0.15, friction: 0.4}
  - {name: block, role: fixed, shape: {type: box, size: [0.10, 0.06, 0.20]},
     pose: {xyz: [0.72, -0.075, 0.50]}, friction: 0.5}
uncertainty: {position_sigma: 0.01, yaw_sigma: 0.05}
