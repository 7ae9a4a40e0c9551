# example-robot-data's UR5 on a table picks a 0.3 kg cylinder and places it 0.35 m to its
# left: 10 grasps (6 from the side facing the robot, 4 from the top). No seed is given:
# the robot's default seed and the IK branches (params.ik.branches) find the arm
# configurations that keep the arm off the table (docs/method.md#ik-branches).
#
# The URDF and its meshes come from the example-robot-data Python package
# (`pip install example-robot-data`); point ROS_PACKAGE_PATH at its share directory:
#   export ROS_PACKAGE_PATH=$(python -c 'import importlib.metadata as m; print(m.distribution("example-robot-data").locate_file("cmeel.prefix/share"))')
#   pgsel rank assets/scenes/erd/ur5_table.yaml
robot:
  urdf: package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
  tcp: tool0
  # A parallel gripper's fingertips, 0.15 m out along the flange's axis.
  tcp_offset: {position: [0, 0, 0.15]}
gravity: [0, 0, -9.81]
object:
  mass: 0.3
  inertia: {ixx: 4.0e-4, iyy: 4.0e-4, izz: 1.8e-4}
  shape: {cylinder: {radius: 0.035, height: 0.12}}
trajectory:
  dt: 0.03
  profile: min_jerk
  keyframes:
    - {t: 0.0, position: [0.45, -0.15, 0.065]}
    - {t: 1.5, position: [0.45, 0.025, 0.25]}
    - {t: 3.0, position: [0.45, 0.2, 0.065]}
grasps_sample:
  side: {heights: [-0.02, 0.02], angles: [150, 180, 210]}
  top: {yaws: [0, 45, 90, 135]}
obstacles:
  # The table the robot stands on (its top 5 mm below the base plate).
  - {id: table, box: {size: [1.4, 1.6, 0.04]}, pose: {position: [0.3, 0, -0.025]}}
weights: {collision: 1, torque: 1, safety: 1, manipulability: 1}
