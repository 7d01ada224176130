# VO emulator (sim/nodes/vo_emulator.cpp): what an SVO-style VO reports, made from the truth.
# Meaning and model of every value: docs/vo_emulator.md. Defaults are the thesis' VO.
scale:
  mode: fixed          # fixed: lambda below; depth: lambda = map_depth / scene depth at each init (SVO)
  lambda: 1.26         # VO units per metre (thesis 4.6.2)
  map_depth: 1.0       # [VO units], depth mode only
noise:
  position_sigma: 0.005        # [VO units] per axis (thesis Table 4.1)
  orientation_sigma_deg: 0.2   # [deg] per axis
  scene_depth_rel_sigma: 0.01  # relative noise of VoStatus.scene_depth (mean depth of the view)
drift:                 # random walks, restarted with every map
  position: 0.0        # [VO units / sqrt(s)]
  yaw_deg: 0.0         # [deg / sqrt(s)]
  scale: 0.0           # relative [1 / sqrt(s)]
offset:                # constant offset of the frame `vision`
  position: [0.0, 0.0, 0.0]    # [VO units]
  rpy_deg: [0.0, 0.0, 0.0]     # [deg]
init:
  frames: 10           # consecutive textured frames before TRACKING
  translation: 0.03    # [m] camera translation over them (parallax: 12 px at 1 m, f = 400 px)
tracking:
  quality_lost: 0.3         # view feature quality below which tracking fails
  quality_recover: 0.4      # at or above which it recovers (>= quality_lost)
  relocalize_timeout: 0.5   # [s] RELOCALIZING before LOST (thesis 5.2.1)
  min_height: 0.1           # [m] camera above ground; lower tracks nothing (thesis 5.4)
  max_frame_gap: 0.1        # [s] longer without frames (camera blackout) = tracking failed
  max_features: 120         # n_tracked_features at quality 1
  lost_auto_reset: 0.0      # [s] after LOST, reset by itself; 0 = wait for /vo/reset
dropout:
  windows: []               # scripted [start, end, start, end, ...] [s, sim time]
  rate: 0.0                 # random dropouts [1/s]
  min_duration: 0.1         # [s]
  max_duration: 1.0         # [s]
bad_init:                   # faulty map after initialisation: pose jumps, then failure (thesis 5.2.2)
  probability: 0.0
  frames: 30
  jump_probability: 0.2     # per frame during the first `frames`
  jump: 0.3                 # [VO units]
latency: 0.02               # [s] measurement published at image stamp + latency (< frame period)
map:
  cell: 0.15                # [m] ground grid of candidate points
  point_quality: 0.5        # minimum feature quality of a map point
  max_points: 150
  keyframe_distance: 0.1    # new keyframe when the camera moved > this x its height
  pixel_sigma: 1.0          # [px] feature noise driving the triangulation covariance
  max_keyframes: 10
seed: 1
# Node only:
frames:
  vision: vision            # frame_id of vo/pose, vo/status, vo/map, vo/points (the VO's world V)
world_path: ""              # world YAML for the feature quality; "" = the scenario's, else rich everywhere
scenario_file: ""           # scenario YAML whose `world` is used when world_path is empty
footprint_grid: 5           # grid x grid rays sample the view's feature quality
