# Flight scenario "soak" (format: docs/sim.md; issue 15, scripts/soak.py, docs/reliability.md).
# 30.5 minutes: the hand launch of every scenario, then config/missions/soak.yaml (squares and
# wide loops at three heights, figure-8 laps), with the disturbance scenario's pushes and a
# gust now and then, so every node sees the whole flight envelope many times over.
duration: 1830.0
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
  - {start: 300.0, duration: 1.5, force: [-2.6, 0.0, -1.2]}
  - {start: 900.0, duration: 1.5, force: [0.0, 2.6, -1.2]}
  - {start: 1500.0, duration: 1.5, force: [2.6, 0.0, 1.2]}
wind:                    # air velocity [m/s], world axes
  - {start: 600.0, duration: 60.0, velocity: [0.0, 1.0, 0.0]}
  - {start: 1200.0, duration: 60.0, velocity: [0.7, -0.7, 0.0]}
