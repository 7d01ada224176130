# position_fuser (docs/fusion.md). Noise values are tuned for consistency on the hand-held
# Monte Carlo (test/fusion/test_consistency.cpp), not copied from thesis Table 4.1:
# the thesis' sigma_b = sigma_lambda = 1e-6 freeze bias and scale (no drift can be tracked).

# Filter noise (thesis 4.31-4.33, Table 4.1)
sigma_a: 0.6             # jerk density of the acceleration random walk [m/s^3/sqrt(Hz)] (thesis 0.5)
sigma_b: 3.0e-3          # bias random walk [m/s^2/sqrt(s)] (thesis 1e-6); also absorbs slow tilt errors
sigma_scale: 4.0e-4      # relative scale random walk [1/sqrt(s)] (thesis 1e-6 absolute)
sigma_as: 0.08           # accelerometer noise per 400 Hz sample [m/s^2] (MPU6050: 400 ug/sqrt(Hz))
sigma_vs: 0.005          # VO position noise [VO units] (thesis 0.005); match the VO's real error
use_vo_covariance: false # true: use /vo/pose covariance instead of sigma_vs (if positive)

# Initialisation (thesis 4.6.2, 5.2.2)
initial_scale: 10.0              # lambda0 [VO units/m]
initial_inverse_scale_std: 1.0   # std of 1/lambda0 [m/VO unit]
initial_position_std: 0.02       # [m]
initial_velocity_std: 0.3        # [m/s]
initial_accel_std: 0.5           # [m/s^2]
initial_bias_std: 0.2            # [m/s^2]
reinit_from_last_scale: true     # re-initialise from the last healthy scale ...
reinit_inverse_scale_rel_std: 0.3  # ... with this relative std of 1/lambda
scale_handover:                  # re-initialisation in hover: new scale = VO scene depth / camera height
  enabled: true                  # (height carried over the loss by the IMU-only bridge)
  rel_std: 0.02                  # relative std of the hand-over (floor flatness, depth noise)
  max_bridge: 5.0                # [s] longest bridge whose height is trusted
  min_height: 0.2                # [m] camera lower than this: no hand-over
  floor_gain: 0.05               # running mean of the floor height over VO frames while healthy
  converged_rel_std: 0.06        # std(lambda)/lambda for HEALTHY after a hand-over (hold needs little: docs/fusion.md)
  camera_axis_S: [0.0, 0.0, -1.0]  # optical axis in the IMU frame (config/airframe.urdf)
init_good_count: 20              # consecutive good VO measurements before the filter starts
vo_max_speed: 10.0               # [VO units/s] faster VO motion is a jump

# Health (thesis 5.2.1, 5.2.3)
vo_loss_timeout: 0.5             # [s] no good VO -> lost, vo/reset
vo_reset_wait: 1.0               # [s] ignore VO after vo/reset until it re-initialises
vo_reset_retry: 3.0              # [s] repeat vo/reset while lost and no good VO (not while the VO initialises)
scale_min: 0.2
scale_max: 5.0
converged_scale_rel_std: 0.01    # std(lambda)/lambda for INITIALISING -> HEALTHY
converged_hold: 0.3              # [s] ... held that long with a steady scale
max_mean_nis: 6.0                # ... and the running mean vision NIS below this (3 expected)
nis_filter_gain: 0.05
gate_nis: 16.27                  # innovation gate when healthy (chi-square 3 dof, 99.9 %)
init_gate_nis: 200.0             # gate while the scale converges (giant jumps only)
max_consecutive_rejects: 8       # gated VO in a row -> lost
bias_adapt:                      # an IMU bias step: sigma_b x (mean NIS / (nis / 3))^2 along each E axis the VO disagrees on (docs/fusion.md)
  nis: 6.0                       # 3-dof vision NIS (before the soft gate) above which sigma_b grows; a third of it per axis
  gain: 0.5                      # first-order mean of that NIS (about two VO frames)
  max_factor: 1.0                # OFF (1): at 1000 it carries the IMU bias steps, but slowed the bag's scale convergence (16.7 s, limit 12) and the square blackout's hand-over (docs/fusion.md)
max_state_variance: 10000.0       # any variance above -> diverged -> lost

# Delay buffer (thesis 5.2.4): latency comes from the stamps
history: 0.5                     # [s] of filter states and IMU samples kept
inertial_bridge: 1.0              # [s] IMU-only propagation after a loss, seeds the re-initialisation
max_imu_gap: 0.1                 # [s] IMU gap -> lost
latency_filter_gain: 0.1

# Node
imu_timeout: 0.2                 # [s] without imu/data on the wall clock and the ROS clock -> lost
publish_tf: true                 # TF frames/world -> frames/body at IMU rate
vo_apply_delay: 0.0              # [s] vo/pose and vo/status fused at the first IMU sample stamped this long after them; 0: on arrival (sim_flight.launch sets it in lockstep with the VO emulator)
frames:
  world: world                   # frame_id of odom (the fuser's E: the VO's origin, gravity-aligned)
  body: base_link                # child_frame_id of odom and of the TF (S = the IMU frame)
  vision: vision                 # vo/pose is dropped (counted) in any other non-empty frame
orientation_std: 0.01            # [rad] odom orientation std when imu/data has no covariance
angular_velocity_std: 0.005      # [rad/s] same for the twist
# Optical-flow velocity (flow/twist) and range aiding (docs/flow.md); without those inputs nothing changes.
flow:
  timeout: 0.1          # [s] flow healthy while its last applied velocity is this recent
  gate_nis: 13.82       # 2-dof chi-square 99.9 %
  max_bridge: 60.0      # [s] longest VO outage held HEALTHY on flow and range (a hovering VO waits for parallax to start a new map)
  range_std: 0.01       # [m] range noise ...
  range_rel_std: 0.005  # ... plus this fraction of the range
  range_gate_nis: 10.83 # 1-dof chi-square 99.9 %
  floor_gain: 0.05      # running mean of the floor height from the range while the VO holds the height
  range_axis_S: [0.0, 0.0, -1.0]  # the range finder's beam in the IMU frame
  start_without_vo: false  # true: HEALTHY on flow and range before the VO's first map (close-to-ground take-off)
  start_range_age: 0.1     # [s] newest range reading at most this old for that start
  apply_delay: 0.0         # [s] a flow sample is fused at the first IMU sample stamped this long after it; 0: on arrival (sim_flight.launch sets it in lockstep)
