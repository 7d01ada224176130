# Flight scenario "disturbance" (format: docs/sim.md). Hover, pulled away three times (thesis 5.3.3: 0.7 m in -x, 0.3 m in -z).
# The hand holds the vehicle at about 1 m and wiggles it gently (VO initialisation, thesis 5.4),
# the button is pressed at 12 s and the hand lets go 1 s later; config/missions/disturbance.yaml says
# what the vehicle is then asked to do.
duration: 60.0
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
pushes:                  # force [N] on the CoM, world axes
  - {start: 22.0, duration: 1.5, force: [-2.6, 0.0, -1.2]}
  - {start: 32.0, duration: 1.5, force: [-2.6, 0.0, -1.2]}
  - {start: 42.0, duration: 1.5, force: [-2.6, 0.0, -1.2]}
wind:                    # air velocity [m/s], world axes
  - {start: 49.0, duration: 5.0, velocity: [0.0, 1.0, 0.0]}
