# Flight scenario "dead_imu_stall" (format: docs/sim.md): the hover's hand launch, then the IMU
# dies in flight (no /imu/data_raw at all while /clock runs on) for 2 s at 18 s. The controller's IMU failsafe must switch the
# motors off within imu/timeout (docs/control.md "IMU failsafe"); test/integration/flight_dead_imu_stall.test.
duration: 22.0
world: config/worlds/default.yaml
motion:
  type: hand_hold
  origin: [0.0, 0.0, 1.0]
  yaw0_deg: 0.0
  rest: 2.0              # [s] still after power-on (the attitude filter measures the gyro bias)
  hold_wiggle: 0.08      # [m] the user wiggles the vehicle until the estimate is healthy (thesis 5.4)
  hold_frequency: 0.7    # [Hz]
  hold_tilt_deg: 5.0
release:
  on_button: true
  delay: 1.0             # [s] after the press
buttons:                 # pressed during [time, time + duration): short = press, long = hold
  - {time: 12.0, duration: 0.2}
imu_faults:              # [start, start + duration): kind nan (NaN samples) or stall (none sent)
  - {start: 18.0, duration: 2.0, kind: stall}
