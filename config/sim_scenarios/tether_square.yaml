# Flight scenario "tether_square" (format: docs/sim.md, power block: docs/power.md). The square
# of scenario "square" on the power tether (config/power.yaml power/tether): the tether's weight
# grows with the distance from its ground anchor at the origin, its drag with the speed.
duration: 52.0
world: config/worlds/default.yaml
motion:
  type: hand_hold
  origin: [0.0, 0.0, 1.0]
  yaw0_deg: 0.0
  rest: 2.0
  hold_wiggle: 0.08
  hold_frequency: 0.7
  hold_tilt_deg: 5.0
release:
  on_button: true
  delay: 1.0
buttons:
  - {time: 12.0, duration: 0.2}
power:
  model: tether
