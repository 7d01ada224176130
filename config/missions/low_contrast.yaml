# sim_flight scenario:=low_contrast: climb 0.5 m, fly 3 m along x over the world's
# low-contrast region and back (thesis figure 6.3; the planner may steer around it).
mission:
  name: low_contrast
  start_delay: 2.0
  speed: 0.3
  ramp_time: 1.5
  blend_corners: false
  waypoints: [0.0, 0.0, 0.5, 2.0,
              3.0, 0.0, 0.5, 5.0,
              0.0, 0.0, 0.5, 3.0]
  end_hold: 2.0
