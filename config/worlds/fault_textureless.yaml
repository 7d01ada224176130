# Fault-matrix world (docs/reliability.md): the default floor with a texture-less region (uniform
# grey) under the square's first corner. The square (config/missions/square.yaml, from the hold
# point near the origin) flies into it on its first side: at 1.5 m the camera sees about
# 2.4 m x 1.8 m of floor, and from x = 1.7 m on more than 70 % of it is bare, below the VO's
# tracking threshold (the emulator: quality_lost 0.3). Format: docs/sim_camera.md.
texture:
  generate: {kind: rich, seed: 1, feature_size: 0.02}
  metres_per_pixel: 0.005
  size: [20.0, 20.0]
  centre: [0.0, 0.0]
regions:
  - {rectangle: {min: [1.2, -2.5], max: [4.5, 1.0]}, paint: uniform, grey: 118}
