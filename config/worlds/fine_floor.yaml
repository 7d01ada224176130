# A generated feature-rich floor fine enough for a camera a few centimetres to 1 m above it
# (the close-to-ground take-off, scenario low_takeoff, docs/flow.md): the default floor's 5 mm
# texels are magnified to smooth blobs at the flow camera's 1.7 mm per pixel at 0.3 m, where
# real floors (carpet, concrete, wood grain) still show texture. 0.5 mm texels, features from
# 2.5 mm up, 3 m x 3 m centred on the origin (6000 x 6000 texels, 36 MB). Format: docs/sim_camera.md.
texture:
  generate: {kind: rich, seed: 1, feature_size: 0.0025}
  metres_per_pixel: 0.0005
  size: [3.0, 3.0]
  centre: [0.0, 0.0]
