# Realistic camera profile (issue 13), `camera:=realistic` in sim_flight.launch,
# sim_estimation.launch and launch/include/quad_sim.launch: the default camera of
# config/camera.yaml (same lens, sensor and noise) with what a real one adds, so the VO is
# measured on more than the ideal renderer gives it:
# - 8 ms exposure (twice the default) with motion blur over 4 sub-frames, auto exposure on;
# - camera_info off from the rendering lens by a calibration's leftovers: +1 % focal length
#   (3.65 px) and D + [0.003, -0.001, 0, 0] (0.4 px at 45 deg off axis, 0.9 px in the corners);
# - images stamped 5 ms late against the IMU clock (a camera-IMU time offset).
# The low boxes on the floor are in the world: world:=config/worlds/default_boxes.yaml.
# Parameters: docs/sim_camera.md.
width: 640
height: 480
distortion_model: equidistant
K: [365.0, 0.0, 320.8,
    0.0, 365.0, 241.2,
    0.0, 0.0, 1.0]
D: [-0.012, 0.018, -0.009, 0.0015]

calibration_error:
  focal_scale: 1.01
  D_offset: [0.003, -0.001, 0.0, 0.0]
time_offset: 0.005          # [s] stamp = true middle of the exposure + 5 ms
transfer_latency: 0.01      # [s] stamp to image published (as config/camera.yaml)

render:
  frame_rate: 40.0
  exposure_time: 0.008      # [s] 1.6 px of smear at 1 m/s and 1 m height
  subframes: 4
  gain: 1.0
  gain_steps: []
  auto_exposure: true
  ae_target: 110.0
  ae_time_constant: 1.0
  ae_min_scale: 0.1
  ae_max_scale: 3.0         # 24 ms at most: within the 25 ms frame period
  vignetting_exponent: 1.0
  read_noise: 1.5
  shot_noise: 0.04
  noise_bank_frames: 4
  sky_grey: 128.0
  lod_bias: 0.0
  line_time: 0.0
  level_blend: 0.5
