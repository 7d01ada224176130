# The active-SLAM test floor of thesis 6.5 / figure 6.3: feature-rich square carpets on a
# pure grey floor, so a downward VO only tracks over the carpets and loses accuracy towards
# their edges. Layout (world metres, the vehicle starts at the origin):
#   carpet A  3 m x 3 m centred on (0, 0)
#   carpet B  2 m x 2 m centred on (4, 0)   1.5 m of bare grey floor between A and B
#   runner    a 0.8 m wide textured strip north of both (y 2.2..3.0) with connectors down
#             to each carpet: the longer, trackable way from A to B (thesis figure 6.1)
#   faded     a 2 m x 2 m carpet at (0, -4) washed out to 12 % contrast
texture:
  generate: {kind: rich, seed: 2, feature_size: 0.02}
  metres_per_pixel: 0.005
  size: [14.0, 14.0]
  centre: [1.0, 0.0]
regions:
  - {rectangle: {min: [-6.1, -7.1], max: [8.1, 7.1]}, paint: uniform, grey: 118}
  - {rectangle: {min: [-1.5, -1.5], max: [1.5, 1.5]}, paint: texture}     # carpet A
  - {rectangle: {min: [3.0, -1.0], max: [5.0, 1.0]}, paint: texture}      # carpet B
  - {rectangle: {min: [-1.5, 2.2], max: [5.0, 3.0]}, paint: texture}      # runner
  - {rectangle: {min: [0.3, 1.5], max: [1.1, 2.2]}, paint: texture}       # connector A
  - {rectangle: {min: [3.6, 1.0], max: [4.4, 2.2]}, paint: texture}       # connector B
  - {rectangle: {min: [-1.0, -5.0], max: [1.0, -3.0]}, paint: low_contrast, contrast: 0.12}
