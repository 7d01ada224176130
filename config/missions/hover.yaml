# Setpoint script for sim_flight scenario:=hover, read by the mission node. Positions are
# relative to the point where the controller reached POSITION_HOLD after the hand launch
# (about 1 m above the floor); [x, y, z, dwell] quadruples, dwell [s] at the waypoint.
mission:
  name: hover
  start_delay: 2.0       # [s] in POSITION_HOLD before the script starts
  speed: 0.25            # [m/s] cruise speed between waypoints
  ramp_time: 1.0         # [s] raised-cosine speed ramps
  blend_corners: true
  waypoints: [0.0, 0.0, 0.5, 60.0]   # climb to 1.5 m, hold 60 s
  end_hold: 2.0
