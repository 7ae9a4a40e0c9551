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
  - {id: g1, position: [0, 0, 0.001]}
  - {id: g2, position: [0, 0, 0.002]}
  - {id: g3, position: [0, 0, 0.003]}
  - {id: g4, position: [0, 0, 0.004]}
  - {id: g5, position: [0, 0, 0.005]}
  - {id: g6, position: [0, 0, 0.006]}
  - {id: g7, position: [0, 0, 0.007]}
  - {id: g8, position: [0, 0, 0.008]}
  - {id: g9, position: [0, 0, 0.009]}
