# sim_flight scenario:=square mission:=goal_step active:=true (issue 12, docs/planning.md): the
# goal 0.5 m up, then 3 m along x, each moved at 3 m/s (far faster than the planner's v_max, so
# the planner sees a step), held 15 s: how fast and how close the active planner arrives.
mission:
  name: goal_step
  start_delay: 2.0
  speed: 3.0
  ramp_time: 0.5
  blend_corners: false
  waypoints: [0.0, 0.0, 0.5, 5.0,
              3.0, 0.0, 0.5, 15.0]
  end_hold: 2.0
