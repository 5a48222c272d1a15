# Bad input for kpmp check: a blocker turned by 1e300 rad.
# Expected: an error at line 25, key objects[1].pose.rpy.
name: bad_example
robot:
  urdf: ../../../configs/robots/kuka_lwr_gripper.urdf
  base_pose: {xyz: [0, 0, 0.4]}
  end_effector: gripper_tcp
  initial_joints: [0.0, 0.1, 0.0, 1.9, 0.0, -0.6, 0.0]
  gripper_opening: 0.08
  friction: 0.8
table:
  size: [1.0, 1.2, 0.04]
  pose: {xyz: [0.65, 0, 0.38]}
  friction: 0.5
objects:
  - name: target
    role: target
    shape: {type: cylinder, radius: 0.025, length: 0.15}
    pose: {xyz: [0.72, 0.0, 0.475]}
    mass: 0.2
    friction: 0.6
  - name: blocker
    role: manipulatable
    shape: {type: box, size: [0.06, 0.12, 0.10]}
    pose: {xyz: [0.57, 0.0, 0.45], rpy: [0, 0, 1e300]}
    mass: 0.3
    friction: 0.5
  - name: wall
    role: fixed
    shape: {type: box, size: [0.12, 0.04, 0.20]}
    pose: {xyz: [0.72, 0.11, 0.50]}
uncertainty: {position_sigma: 0.01, yaw_sigma: 0.05}
