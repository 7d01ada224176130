# sim_flight scenario:=low_contrast mission:=low_contrast_straight (issue 12, docs/planning.md):
# the passive comparison of low_contrast_goal: climb 1.0 m over carpet A, then the straight
# line to the same goal on carpet B (4 m east, 0.5 m north) at 0.5 m/s, the planner's v_max,
# across the 1.5 m of bare grey floor.
mission:
  name: low_contrast_straight
  start_delay: 2.0
  speed: 0.5
  ramp_time: 1.5
  blend_corners: false
  waypoints: [0.0, 0.0, 1.0, 2.0,
              4.0, 0.5, 1.0, 14.0]
  end_hold: 2.0
