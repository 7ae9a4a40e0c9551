# The bundled sliding door (sliding_door.yaml, the paper's motivating example) on
# example-robot-data's Panda with its collision meshes (each link's STL, as its convex
# hull) instead of the bundled Panda's capsules: the same door leaf, trajectory, 15 grasps,
# fixed leaf and seed, so that the two are comparable (benches/rank.rs, benches/peer/).
#
# The URDF and its meshes come from the example-robot-data Python package
# (`pip install example-robot-data`); point ROS_PACKAGE_PATH at its share directory:
#   export ROS_PACKAGE_PATH=$(python -c 'import importlib.metadata as m; print(m.distribution("example-robot-data").locate_file("cmeel.prefix/share"))')
#   pgsel rank assets/scenes/erd/panda_door.yaml
robot:
  urdf: package://example-robot-data/robots/panda_description/urdf/panda.urdf
  tcp: panda_hand_tcp
  # The bundled scenes' seed (the bundled Panda's default, its ready pose).
  seed: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
object:
  mass: 2.0
  inertia: {ixx: 0.2, iyy: 0.14, izz: 0.07}
trajectory:
  dt: 0.02
  profile: min_jerk
  keyframes:
    - {t: 0.0, position: [0.6, -0.15, 0.55]}
    - {t: 2.0, position: [0.6, 0.1, 0.55]}
grasps:
  - {id: bar-h0-up, position: [-0.05, 0.3, -0.08], quaternion: [0.0, 0.7071067811865475, 0.0, 0.7071067811865476]}
  - {id: bar-h0-down, position: [-0.05, 0.3, -0.08], quaternion: [0.7071067811865475, 0.0, 0.7071067811865476, 0.0]}
  - {id: side-h0, position: [-0.05, 0.31, -0.08], quaternion: [-0.5, -0.5, 0.5, -0.5]}
  - {id: bar-h1-up, position: [-0.05, 0.3, -0.04], quaternion: [0.0, 0.7071067811865475, 0.0, 0.7071067811865476]}
  - {id: bar-h1-down, position: [-0.05, 0.3, -0.04], quaternion: [0.7071067811865475, 0.0, 0.7071067811865476, 0.0]}
  - {id: side-h1, position: [-0.05, 0.31, -0.04], quaternion: [-0.5, -0.5, 0.5, -0.5]}
  - {id: bar-h2-up, position: [-0.05, 0.3, 0.0], quaternion: [0.0, 0.7071067811865475, 0.0, 0.7071067811865476]}
  - {id: bar-h2-down, position: [-0.05, 0.3, 0.0], quaternion: [0.7071067811865475, 0.0, 0.7071067811865476, 0.0]}
  - {id: side-h2, position: [-0.05, 0.31, 0.0], quaternion: [-0.5, -0.5, 0.5, -0.5]}
  - {id: bar-h3-up, position: [-0.05, 0.3, 0.04], quaternion: [0.0, 0.7071067811865475, 0.0, 0.7071067811865476]}
  - {id: bar-h3-down, position: [-0.05, 0.3, 0.04], quaternion: [0.7071067811865475, 0.0, 0.7071067811865476, 0.0]}
  - {id: side-h3, position: [-0.05, 0.31, 0.04], quaternion: [-0.5, -0.5, 0.5, -0.5]}
  - {id: bar-h4-up, position: [-0.05, 0.3, 0.08], quaternion: [0.0, 0.7071067811865475, 0.0, 0.7071067811865476]}
  - {id: bar-h4-down, position: [-0.05, 0.3, 0.08], quaternion: [0.7071067811865475, 0.0, 0.7071067811865476, 0.0]}
  - {id: side-h4, position: [-0.05, 0.31, 0.08], quaternion: [-0.5, -0.5, 0.5, -0.5]}
obstacles:
  - {id: fixed_leaf, box: {size: [0.02, 0.6, 0.9]}, pose: {position: [0.65, -0.4, 0.55]}}
params:
  # As in sliding_door.yaml (there for the bundled Panda's capsule model), so that the
  # two scenes run the same checks.
  allowed_self_contacts: [[panda_link5, panda_link7]]
