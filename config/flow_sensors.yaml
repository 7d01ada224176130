# quad_sim's flow sensors (loaded under its "flow_sensors/" namespace; docs/flow.md): a
# PX4Flow-like pair under the body, a sonar range finder and a narrow downward flow camera.
# Off unless `enabled` (launch argument flow:=true): existing runs are unchanged.
enabled: false
range_frame: base_link     # the beam is axis_S of this frame (sensor_msgs/Range: along its x otherwise)
range:                     # sonar (PX4Flow's ultrasonic sensor, thesis 3.5.4)
  rate: 40.0               # [Hz] 20-50
  min_range: 0.3           # [m] nearer: -Inf (REP 117)
  max_range: 5.0           # [m] farther: +Inf, no echo
  noise_std: 0.005         # [m] white noise ...
  noise_rel_std: 0.005     # ... plus this fraction of the range
  dropout_probability: 0.02  # readings without an echo (soft floors)
  max_incidence: 0.5       # [rad] beam-to-normal angle beyond which no echo returns
  field_of_view: 0.5       # [rad] beam width
  axis_S: [0.0, 0.0, -1.0] # beam direction in base_link
# The flow camera: mounted as the main camera (config/airframe.urdf base_link -> camera), a
# 64 x 64 pinhole image with a 21 deg field of view at 100 Hz (PX4Flow: 752 x 480 binned 4x and
# cropped, 21 deg lens, 100 Hz+). Its own renderer: a main-camera blackout (the scenarios'
# camera_blackouts) leaves it running, as a VO failure does on the vehicle.
flow_camera:
  width: 64
  height: 64
  distortion_model: plumb_bob
  K: [172.7, 0.0, 31.5,
      0.0, 172.7, 31.5,
      0.0, 0.0, 1.0]
  D: [0.0, 0.0, 0.0, 0.0, 0.0]
  render:
    frame_rate: 100.0
    exposure_time: 0.002   # [s] short: a high-rate sensor with a bright lens
    subframes: 1
    gain: 1.0
    vignetting_exponent: 0.0
    read_noise: 1.5        # [DN]
    shot_noise: 0.04       # [DN^2 per DN]
