# sim_flight scenario:=dead_imu_stall: hold the launch point until the IMU dies (the scenario).
mission:
  name: dead_imu_stall
  start_delay: 2.0
  speed: 0.25
  ramp_time: 1.0
  waypoints: [0.0, 0.0, 0.0, 20.0]
  end_hold: 2.0
