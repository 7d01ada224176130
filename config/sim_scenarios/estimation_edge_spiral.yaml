# Estimation scenario "edge_spiral" (sim_estimation.launch trajectory:=edge_spiral; the
# planner's quality-trend rostest, thesis 6.5 figures 6.4, 6.5): carried at 1.5 m (the flight height
# of the low_contrast mission, for which the planner's m_min, m_max are tuned) over the
# low_contrast world's carpet A (3 m square at the origin) along a horizontal spiral whose
# radius swings from 0.2 m out to 1.75 m, past the carpet's edge, and back (a VO that loses track
# starts a new, sparse map: the thesis measured with a VO tracking throughout).
duration: 60.0
world: config/worlds/low_contrast.yaml
motion:
  type: spiral
  origin: [0.2, 0.0, 1.5]
  yaw0_deg: 0.0
  size: 1.75                 # [m] largest radius: 0.35 m past the edge, where the VO still tracks
  height: 0.05               # [m] vertical wiggle
  period: 6.0                # [s] one turn
  rest: 2.0
  ramp: 2.0
  tilt_amplitude_deg: 5.0
  yaw_amplitude_deg: 10.0
