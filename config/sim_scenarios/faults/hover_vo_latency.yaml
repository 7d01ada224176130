# Fault-matrix cell hover_vo_latency: the hover scenario with the fault 'vo_latency' (docs/reliability.md).
# Written by scripts/fault_matrix.py --write-scenarios: edit the table there, not this file.
duration: 36.0
world: config/worlds/default.yaml
motion:
  type: hand_hold
  origin: [0.0, 0.0, 1.0]
  yaw0_deg: 0.0
  rest: 2.0
  hold_wiggle: 0.08
  hold_frequency: 0.7
  hold_tilt_deg: 5.0
release: {on_button: true, delay: 1.0}
buttons:
- {time: 12.0, duration: 0.2}
faults:
- {kind: vo_latency, start: 22.0, duration: 0.025, latency: 0.1}
