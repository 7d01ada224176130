# Estimation scenario "handheld" (sim_estimation.launch trajectory:=handheld, format: docs/sim.md):
# the vehicle is carried along a hand-held-style handheld (thesis 4.6) for the whole run; no release.
duration: 120.0
world: config/worlds/default.yaml
motion:
  type: handheld
  origin: [0.0, 0.0, 1.5]     # [m] start of the path (cube, handheld: its centre)
  yaw0_deg: 0.0
  size: 2.0                   # [m] random walk in a 2 m wide box
  height: 1.0                 # [m] vertical extent
  period: 10.0                 # [s] time scale of the walk
  rest: 2.0                  # [s] still after power-on (gyro bias at rest)
  ramp: 2.0                  # [s] smooth start from rest
  tilt_amplitude_deg: 15.0   # roll/pitch wiggle (tilt stays <= 30 deg)
  yaw_amplitude_deg: 30.0
