robot:
  urdf: builtin:panda
object:
  mass: 0.4
  inertia: {ixx: 1e-3, iyy: 1e-3, izz: 5e-4}
trajectory:
  dt: 0.05
  keyframes:
    - {t: 0.0, position: [0.45, -0.1, 0.3]}
    - {t: 0.5, position: [0.45, 0.0, 0.3]}
grasps:
  - {id: down, position: [0, 0, 0], quaternion: [1, 0, 0, 0]}
