# sim_flight scenario:=low_contrast mission:=low_contrast_goal active:=true (issue 12,
# docs/planning.md): climb 1.0 m over carpet A, then one goal on carpet B, 4 m east and 0.5 m
# north, across the 1.5 m of bare grey floor. The points move at 3 m/s, far faster than the
# planner's v_max, so the planner is given the goal itself (thesis figure 6.1: it steers where
# the view keeps texture). The passive comparison flies the straight line to the same goal:
# mission low_contrast_straight.
mission:
  name: low_contrast_goal
  start_delay: 2.0
  speed: 3.0
  ramp_time: 0.5
  blend_corners: false
  waypoints: [0.0, 0.0, 1.0, 4.0,
              4.0, 0.5, 1.0, 20.0]
  end_hold: 2.0
