# Flight scenario "tether_supply_loss" (docs/power.md): a tethered hover whose ground supply goes
# away at 30 s for good. The backup battery carries the vehicle; the controller holds for
# power/supply_loss_hold (config/controller.yaml) and then lands (thesis 7.4: the backup
# battery gives about 1 minute to land). Mission: hover.
duration: 65.0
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
  supply_losses:
    - {start: 30.0, duration: 1000.0}
