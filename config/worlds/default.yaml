# Default world: a generated feature-rich floor (multi-scale noise, random blobs, polygons and
# lines: corners and edges at every scale from 2 cm up), 20 m x 20 m centred on the origin at
# 5 mm per texel (4000 x 4000 texels, 16 MB, 21 MB with the render pyramid).
# Format: docs/sim_camera.md.
texture:
  generate: {kind: rich, seed: 1, feature_size: 0.02}
  metres_per_pixel: 0.005
  size: [20.0, 20.0]
  centre: [0.0, 0.0]
