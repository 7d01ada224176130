# Loaded over config/flow_sensors.yaml for the close-to-ground take-off and landing
# (sim_flight.launch flow_takeoff:=true, docs/flow.md): a short-range time-of-flight range
# finder (VL53L1X-like: 4 cm to 4 m) in place of the PX4Flow's sonar, whose 0.3 m minimum
# leaves the last 0.3 m of a landing without a range and so without a metric flow.
range:
  min_range: 0.05          # [m] nearer: -Inf (REP 117); the body rests 2.5 cm above the floor
  max_range: 4.0           # [m]
  noise_std: 0.003         # [m]
  noise_rel_std: 0.005
  dropout_probability: 0.01
  field_of_view: 0.44      # [rad] 25 deg cone
