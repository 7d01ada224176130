# sim_flight scenario:=figure8: climb 0.5 m, then two laps of a figure-8 (lemniscate of Gerono,
# 2 m x 1 m) with a 12 s period, phase ramped in and out smoothly.
mission:
  name: figure8
  start_delay: 2.0
  speed: 0.25
  ramp_time: 1.0
  waypoints: [0.0, 0.0, 0.5, 2.0]
  pattern: figure8
  figure8:
    amplitude_x: 1.0     # [m]
    amplitude_y: 1.0     # [m] (y = A_y sin cos: +-0.5 m)
    period: 12.0         # [s] per lap
    laps: 2.0
    ramp_time: 3.0       # [s]
  end_hold: 3.0
