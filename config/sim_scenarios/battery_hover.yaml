# Flight scenario "battery_hover" (docs/power.md): hover on the 3S flight battery until the
# controller lands it at the low-battery threshold. The pack is scaled down to 150 mAh (the
# 1300 mAh pack's OCV curve and internal resistance, 8.7x less charge) so that full to low
# takes about a minute instead of 8.7. Mission: hover.
duration: 95.0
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
  model: battery
  battery:
    capacity_mah: 150.0
