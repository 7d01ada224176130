# sim_flight scenario:=low_takeoff (docs/flow.md): from the hand launch at 0.3 m climb 0.7 m to
# 1 m (passing 0.5 m about 1.5 s after the start), hold while the VO starts its map, fly 1 m
# along x and back, descend to 0.35 m (the second blackout starts at 28.5 s, above 0.5 m), hold
# there on flow and range, then descend into the floor (0.2 m below it: pressed onto it).
mission:
  name: low_takeoff
  start_delay: 1.0
  speed: 0.25
  ramp_time: 1.0
  waypoints: [0.0, 0.0, 0.7, 5.0,
              1.0, 0.0, 0.7, 1.0,
              0.0, 0.0, 0.7, 1.0,
              0.0, 0.0, 0.05, 3.0,
              0.0, 0.0, -0.5, 4.0]
  end_hold: 1.0
