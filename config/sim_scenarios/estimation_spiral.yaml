# Estimation scenario "spiral" (sim_estimation.launch trajectory:=spiral, format: docs/sim.md):
# the vehicle is carried along a hand-held-style spiral (thesis 4.6) for the whole run; no release.
duration: 120.0
world: config/worlds/default.yaml
motion:
  type: spiral
  origin: [0.0, 0.0, 1.2]     # [m] start of the path (cube, handheld: its centre)
  yaw0_deg: 0.0
  size: 1.0                   # [m] largest radius
  height: 0.3                 # [m] vertical wiggle
  period: 10.0                 # [s] one turn
  rest: 2.0                  # [s] still after power-on (gyro bias at rest)
  ramp: 2.0                  # [s] smooth start from rest
  tilt_amplitude_deg: 15.0   # roll/pitch wiggle (tilt stays <= 30 deg)
  yaw_amplitude_deg: 30.0
