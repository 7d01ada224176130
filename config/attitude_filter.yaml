# attitude_filter (docs/attitude.md): Madgwick-style gradient descent on q_ES with a vision
# heading field instead of a magnetometer, thesis 4.3. Angles in degrees where named _deg.
beta: 0.003             # gravity step gain [rad/s]; tilt correction rate <= 2 beta (thesis 0.5 is far too high)
knee_deg: 10.0          # below this error the step is proportional (rate 2 beta err/knee), above normalised (4.16)
zeta: 0.0001            # gyro-bias integral gain on the gravity error (4.22); sweep in docs/attitude.md
startup:
  beta: 5.0             # start-up gain, ramps linearly down to beta
  time: 1.0             # [s]; ends early once converged at rest
acquire:                # used only when the power-on rest was too short to measure the bias
  beta: 0.02
  zeta: 0.005
  time: 60.0            # [s] ramp from these gains down to beta / zeta
rest:                   # power-on rest: the gyro mean is the bias
  gyro_deg_s: 0.6       # max deviation of a gyro sample from the rest mean
  accel_tolerance: 0.5  # [m/s^2] max deviation of an accelerometer sample from the rest mean
  time: 0.25            # [s] of rest before the mean is used
vision:
  enabled: true
  settle_samples: 10    # VO orientations skipped after a (re)initialisation before V -> E is learnt
  align_samples: 20     # V -> E is the mean heading offset over this many VO orientations
  beta: 0.05            # heading step gain [rad/s]
  knee_deg: 5.0
  zeta: 0.002           # gyro-bias gain about gravity
  max_dt: 0.1           # [s] longest VO interval one update may integrate
  rate_gain: 0.5        # [1/s] gyro-bias gain on the VO's relative rotation (all axes; never tilts)
  rate_baseline: 0.5    # [s] the rotation is compared with the VO orientation this long ago
  rate_outlier_deg: 2.0 # larger gyro/VO rotation differences are VO glitches (counted)
accel:
  norm_tolerance: 0.15  # | |a|/g - 1 | above this: not used for the gravity step (counted)
time:
  max_gap: 0.1          # [s] longer gaps restart the integration step
  reinit_jump: 1.0      # [s] a stamp this far backwards (bag loop) reinitialises
history: 0.5            # [s] past orientations kept for delayed VO stamps
bias_limit: 0.2         # [rad/s]
init_from_accel: true
converge:
  angle_deg: 2.0
  tau: 0.5              # [s]
covariance:
  tilt_sigma_deg: 0.5
  heading_sigma_deg: 1.0
  heading_drift_deg_s: 0.3
  unconverged_sigma_deg: 30.0
publish_tf: false
world_frame: world
tf_child_frame: base_link_attitude
