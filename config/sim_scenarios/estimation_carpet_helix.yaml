# Estimation scenario "carpet_helix" (sim_estimation.launch trajectory:=carpet_helix; the
# planner's quality-trend rostest, thesis 6.5 figure 6.6): a vertical helix of 0.5 m radius
# over the centre of the low_contrast world's carpet A, climbing from the 1.5 m flight height (for
# which the planner's m_min, m_max are tuned) by 1.5 m.
duration: 60.0
world: config/worlds/low_contrast.yaml
motion:
  type: helix
  origin: [0.5, 0.0, 1.5]
  yaw0_deg: 0.0
  size: 0.5                  # [m] radius
  height: 1.5                # [m] climb
  period: 6.0
  rest: 2.0
  ramp: 2.0
  tilt_amplitude_deg: 5.0
  yaw_amplitude_deg: 10.0
