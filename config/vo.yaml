# Semi-direct monocular VO: the node src/nodes/vo.cpp (launch/include/vo.launch) around
# monoquad::vo::Odometry.
# Meaning of every value and the measurements behind the defaults: docs/vo.md.
pyramid_levels: 4              # 640 x 480 -> 80 x 60
detector:
  cell_size: 32                # [px] grid cell: at most one feature each
  fast_threshold: 15           # [DN] FAST intensity threshold
  min_corner_score: 25.0       # [DN] a cell's best corner needs this FAST score, else an edgelet
  min_edgelet_gradient: 12.0   # [DN/px]
  border: 8                    # [px] from the image edge
init:
  min_tracks: 50               # fewer KLT tracks: restart from the current frame
  min_disparity: 9.0           # [px] median disparity after removing the IMU rotation
  ransac_threshold: 1.5        # [px] homography inliers (at the image centre)
  min_inlier_ratio: 0.7
  max_normal_error_deg: 12.0   # floor normal against gravity
  max_rotation_error_deg: 3.0  # homography rotation against the IMU's
  klt_window: 21               # [px]
  klt_levels: 3
align:                         # sparse image alignment
  max_level: 2                 # coarsest pyramid level (160 x 120)
  min_level: 1                 # finest (feature alignment refines below)
  max_iterations: 15           # per level
  min_step: 1.0e-4             # [rad, VO units] a smaller twist step ends a level
  estimate_brightness: true    # affine gain and bias per frame
  rotation_prior_sigma_deg: 0.2  # weight of the IMU rotation between frames
feature_align:
  max_iterations: 10
  min_step: 0.01               # [px at the search level] a smaller shift has converged
  max_residual: 12.0           # [DN] RMS after gain and bias: larger is no match
  floor_patches: true          # patches on the level floor, not on spheres (docs/vo.md)
pose:
  outlier_threshold: 2.0       # [px] reprojection error that unlinks a match
  pixel_sigma: 0.5             # [px] lower bound of the measurement noise in the covariance
depth_filter:
  convergence_ratio: 200.0     # converged when sigma < rho_max / this
  min_inlier_ratio: 0.3        # seeds below it are dropped
  max_zmssd: 400.0             # [DN^2] mean zero-mean SSD of an epipolar match
  max_seed_frames: 80
  max_queued: 3                # plain frames waiting for the mapping thread (keyframes never dropped)
tracking:
  max_features: 120            # matched per frame
  min_features: 40             # fewer inliers: tracking failed
  close_keyframes: 12          # keyframes whose points are reprojected (closest first; 12: all of the map)
  structure_points: 20         # points refined per frame
  relocalize_timeout: 0.5      # [s] RELOCALIZING -> LOST (thesis 5.2.3)
map:
  max_keyframes: 12
  keyframe_distance: 0.12      # [scene depths] to every close keyframe
  mapping_thread: true
# The node
frames:
  vision: vision               # frame_id of vo/pose, vo/status, vo/map, vo/points (the VO's world V)
max_orientation_age: 0.1       # [s] a frame in a longer imu/data gap is dropped (counted)
max_orientation_wait: 0.5      # [s of camera time] a frame waits at most this long for the imu/data sample after it
lockstep:
  latency: 0.0                 # [s] > 0 (simulator lockstep, set by vo.launch): outputs released on the
                               # first fusion/state at or after image stamp + latency; 0: at once
