# sim_flight scenario:=soak (issue 15, scripts/soak.py): about 30 minutes of flight, one cycle
# repeated: the 2 m square at +0.5 m, then a wide loop over fresh floor at three heights
# (0.3 to 0.8 m above the hold point) so the VO keeps making and dropping keyframes, back to
# the hold point; then figure-8 laps. Positions relative to the hold point, [x, y, z, dwell].
mission:
  name: soak
  start_delay: 2.0
  speed: 0.5
  ramp_time: 1.0
  blend_corners: true
  waypoints: [0.0, 0.0, 0.5, 3.0,
              2.0, 0.0, 0.5, 0.0,
              2.0, 2.0, 0.5, 0.0,
              0.0, 2.0, 0.5, 0.0,
              0.0, 0.0, 0.5, 3.0,
              3.0, -2.0, 0.8, 2.0,
              -2.0, -2.0, 0.3, 2.0,
              -2.0, 1.0, 0.6, 0.0,
              0.0, 0.0, 0.5, 5.0]
  repeat: 27
  pattern: figure8
  figure8:
    amplitude_x: 1.0     # [m]
    amplitude_y: 1.0     # [m]
    period: 12.0         # [s] per lap
    laps: 4.0
    ramp_time: 3.0       # [s]
  end_hold: 3.0
