# sim_flight scenario:=circle: climb 0.5 m, then two counter-clockwise laps of a circle of 1 m
# radius at 0.5 m/s (centre 1 m behind the hold point), phase ramped in and out smoothly: the
# trajectory scripts/compare_rotorpy.py flies through rotorpy.
mission:
  name: circle
  start_delay: 2.0
  speed: 0.5
  ramp_time: 1.0
  waypoints: [0.0, 0.0, 0.5, 3.0]
  pattern: circle
  circle:
    radius: 1.0          # [m]
    speed: 0.5           # [m/s] cruise
    laps: 2.0
    ramp_time: 2.0       # [s]
  end_hold: 2.0
