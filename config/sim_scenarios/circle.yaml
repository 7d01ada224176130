# Flight scenario "circle" (format: docs/sim.md). Two laps of a 1 m circle at 0.5 m/s.
# The hand holds the vehicle at about 1 m and wiggles it gently (VO initialisation, thesis 5.4),
# the button is pressed at 12 s and the hand lets go 1 s later; config/missions/circle.yaml says
# what the vehicle is then asked to do.
duration: 55.0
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
