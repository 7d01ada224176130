# sim_flight scenario:=disturbance: climb 0.5 m and hold while the simulator pulls the vehicle
# (thesis 5.3.3, figure 5.21: 0.7 m pulls); the controller must recover.
mission:
  name: disturbance
  start_delay: 2.0
  speed: 0.25
  ramp_time: 1.0
  waypoints: [0.0, 0.0, 0.5, 45.0]
  end_hold: 2.0
