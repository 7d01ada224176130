# Flight scenario "tether_hover" (format: docs/sim.md, power block: docs/power.md). Hover on the
# power tether of thesis chapter 7 (config/power.yaml power/tether: 48 V, 10 m twin 22 SWG,
# 500 W converter, 350 mAh backup battery): its weight and drag act on the vehicle, and the
# converter trips once at 40 s (an over-current reset, bridged by the backup battery).
# Launch as hover: the hand holds the vehicle at 1 m and wiggles it, the button at 12 s.
duration: 70.0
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
  converter_resets:        # the converter trips as on an over-current at `time`
    - {time: 40.0, duration: 0.0}
