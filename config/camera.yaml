# Synthetic downward camera (quad_sim loads this file under its private "camera/" namespace).
# The intrinsics are published as sensor_msgs/CameraInfo as they stand here: width, height,
# K (row-major 3x3), distortion_model, D. Model and parameters: docs/sim_camera.md.
#
# Default: global-shutter 640 x 480 mono camera with a ~100 deg (horizontal) fisheye lens, as
# a downward VO needs a wide view at 1 m height (thesis 2.2.2.4: 90 deg fisheye, global shutter).
# For the 752 x 480 sensor with the same lens: width 752, K[2] (cx) 376.3, the rest unchanged.
width: 640
height: 480
distortion_model: equidistant        # equidistant: k1..k4 (OpenCV fisheye); plumb_bob: k1 k2 p1 p2 k3
K: [365.0, 0.0, 320.8,
    0.0, 365.0, 241.2,
    0.0, 0.0, 1.0]
D: [-0.012, 0.018, -0.009, 0.0015]

# What camera_info and the stamps say against the lens above (a real calibration's leftovers;
# config/camera_realistic.yaml sets them). Ideal by default: camera_info is the lens exactly.
calibration_error:
  focal_scale: 1.0          # published fx, fy = K's times this (0.9..1.1)
  D_offset: []              # added to the published D: [] or one value per D coefficient
time_offset: 0.0            # [s] image stamp - true middle of the exposure (+ = stamped late), |.| <= 0.05
transfer_latency: 0.01      # [s] stamp (or exposure end) to image published: readout and transfer, 0..0.05;
                            # quad_sim renders meanwhile, alongside the physics and the other nodes

render:
  frame_rate: 40.0          # [Hz] up to 80 (the uEye of thesis 4.5 ran at up to 80 fps)
  exposure_time: 0.004      # [s] at exposure scale 1; motion blur spans it
  subframes: 1              # poses averaged across the exposure (1 = none: 4 ms at 1 m/s, 1 m up, is < 1 px)
  gain: 1.0                 # output DN per texture DN at exposure scale 1, lighting 1
  gain_steps: []            # [t0, g0, t1, g1, ...]: gain g_i from time t_i [s] on
  auto_exposure: false      # slow auto exposure toward ae_target
  ae_target: 110.0          # [DN] mean image level
  ae_time_constant: 1.0     # [s]
  ae_min_scale: 0.1
  ae_max_scale: 10.0
  vignetting_exponent: 1.0  # relative illumination cos(angle off axis)^n (0 = none): 0.45 in the corners
  read_noise: 1.5           # [DN] standard deviation
  shot_noise: 0.04          # [DN^2 per DN] signal-dependent noise variance
  noise_bank_frames: 4      # precomputed noise frames, cycled with random offsets
  sky_grey: 128.0           # [DN] where the ray misses the texture (horizon, off the floor)
  lod_bias: 0.0             # [pyramid levels] + = blurrier
  line_time: 0.0            # [s] rolling-shutter row delay (0 = global shutter, as the thesis' uEye)
  level_blend: 0.5          # [levels] blend band between pyramid levels (1 trilinear, 0 nearest: pops)
