# The default floor (config/worlds/default.yaml: same generated texture) with low boxes
# standing on it, 10 to 30 cm high, so the world is not a perfect plane (issue 13's realistic
# profile: world:=config/worlds/default_boxes.yaml with camera:=realistic). They are spread
# over the area the estimation trajectories and the flight missions cover (about 5 m x 3 m on
# the origin), several in view at a time at 1.2 m height. Tops and sides show the floor
# texture shifted by texture_offset (sides shaded 0.7), one box is plain grey. For the camera
# only: the simulator has no collision with them (the vehicle flies above 1 m).
# Format: docs/sim_camera.md.
texture:
  generate: {kind: rich, seed: 1, feature_size: 0.02}
  metres_per_pixel: 0.005
  size: [20.0, 20.0]
  centre: [0.0, 0.0]
boxes:
  - {centre: [0.6, 0.3], size: [0.4, 0.3], height: 0.2, texture_offset: [3.1, 1.7]}
  - {centre: [-0.7, -0.4], size: [0.3, 0.3], height: 0.3, texture_offset: [-2.3, 4.1]}
  - {centre: [1.5, -0.6], size: [0.5, 0.25], height: 0.1, texture_offset: [5.2, -3.3]}
  - {centre: [-1.4, 0.7], size: [0.35, 0.45], height: 0.15, texture_offset: [-4.4, -2.6]}
  - {centre: [0.1, -1.1], size: [0.3, 0.4], height: 0.25, texture_offset: [2.2, 6.0]}
  - {centre: [-0.2, 1.2], size: [0.25, 0.25], height: 0.12, grey: 140}
  - {centre: [2.3, 0.5], size: [0.4, 0.4], height: 0.3, texture_offset: [-6.1, 2.9]}
  - {centre: [-2.2, -0.9], size: [0.3, 0.5], height: 0.2, texture_offset: [4.7, 5.5]}
