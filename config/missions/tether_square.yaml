# sim_flight scenario:=tether_square (the square mission on the tether): climb 0.5 m, then a 2 m x 2 m square at 0.5 m/s with blended
# (rounded) corners: the next side starts during the ramp-down of the previous one, so the
# setpoint's velocity and acceleration (feed-forward) stay continuous.
mission:
  name: tether_square
  start_delay: 2.0
  speed: 0.5
  ramp_time: 1.0
  blend_corners: true
  waypoints: [0.0, 0.0, 0.5, 3.0,
              2.0, 0.0, 0.5, 0.0,
              2.0, 2.0, 0.5, 0.0,
              0.0, 2.0, 0.5, 0.0,
              0.0, 0.0, 0.5, 3.0]
  end_hold: 2.0
