# Controller node (src/nodes/controller.cpp, core monoquad_control). Mass, inertia, rotor
# geometry and propulsion come from config/airframe.urdf + config/propulsion.yaml.
# Gains: thesis Table 3.4 rescaled for the 250 mm airframe, see docs/control.md "Gains".
frames:
  world: world                  # frame of /controller/status and /controller/debug
  body: base_link               # frame of /motor_command
attitude:
  # alpha* = -k_p e_R - k_d e_Omega (3.33) in rad/s^2; M* = J alpha* (3.34 corrected).
  k_p: [200.0, 200.0, 30.0]     # [1/s^2]
  k_d: [25.0, 25.0, 10.0]       # [1/s]
  rate_filter_hz: 15.0          # low-pass of Omega* from finite differences of R* (3.32)
  max_rate: 4.0                 # [rad/s] bound of Omega*
position:
  # a* = a_ff - k_i e_p - k_p e_v - k_a (a - a_ff) - k_h int(e_p)   (3.51)-(3.53)
  k_i: [6.0, 6.0, 8.0]          # [1/s^2] on the position error
  k_p: [4.5, 4.5, 5.0]          # [1/s] on the velocity error
  k_a: [0.45, 0.45, 0.5]        # [-] on the measured acceleration (Table 3.4 unchanged)
  k_h: [2.0, 2.0, 4.0]          # [1/s^3] position-error integral (thesis: z only, k'_h)
  # Drag per unit mass [1/s], a* += drag_feedforward * v*: (frame 0.05 N s/m + rotor drag
  # 0.02 /(m/s) x weight 5.9 N) / 0.6 kg in x, y; 0.10 N s/m / 0.6 kg in z (config/quad_sim.yaml).
  drag_feedforward: [0.28, 0.28, 0.17]
  integral_limit: 2.0           # [m/s^2] per axis
  integral_band: 0.06           # [m] integrate only while |e_p| is below (anti-windup)
  accel_filter_hz: 20.0         # low-pass of the measured acceleration
limits:
  thrust_fraction: 0.8          # T_80% of thesis 3.4.2
  max_tilt_deg: 35.0
  min_accel_z: -5.0             # [m/s^2]
  volume_min: [-10.0, -10.0, -0.8]   # [m] world, relative to the (re)initialisation point
  volume_max: [10.0, 10.0, 3.0]
  max_speed: 2.0                # [m/s] setpoint velocity bound
  max_accel: 4.0                # [m/s^2] setpoint acceleration bound
setpoint:
  timeout: 1.0                  # [s] without /setpoint: POSITION_HOLD at the last one
estimate:
  odom_timeout: 0.1             # [s] older /odom counts as lost
  delay_compensation: true      # predict /odom to the IMU time with the IMU (thesis 5.2.4)
  max_prediction: 0.1           # [s]
  fault_holdoff: 0.5            # [s] estimate counted as lost after a NaN odom or fusion state
imu:
  timeout: 0.025                # [s] no valid /imu/data this long: IMU failsafe, motors off (docs/control.md)
open_loop:
  leak_time: 2.0                # [s] leak of the IMU dead-reckoned velocity
  velocity_gain: 2.0            # [1/s] damping on it (thesis 5.2.3: minimise acceleration)
  parallax_amplitude: 0.03      # [m] sway along x, x = A (1 - cos(2 pi f t)): parallax for the VO's new map (0: still)
  parallax_frequency: 0.5       # [Hz]
landing:
  speed: 0.3                    # [m/s]
  leak_time: 3.0                # [s] vertical leak of the dead-reckoned velocity (see docs)
  rate_integral: 2.0            # [1/s^2]
  touchdown_accel_margin: 1.0   # [m/s^2] measured minus thrust-predicted vertical acceleration
  touchdown_time: 0.5           # [s]
  min_time: 1.0                 # [s]
  max_time: 30.0                # [s]
  resume_on_healthy: true
state_machine:
  button_hold_time: 2.0         # [s] holding the button this long disarms
  launch_time: 1.0              # [s] LAUNCH before POSITION_HOLD
  spin_up_time: 0.3             # [s] thrust ramp from zero to the commanded thrust
  arm_timeout: 60.0             # [s]
  open_loop_timeout: 5.0        # [s] estimate not back: LANDING
# power/state (docs/power.md): thrust compensated for the bus voltage, and the power reasons to land.
power:
  voltage_compensation: true    # delta scaled by propulsion nominal_voltage / measured bus voltage
  filter_hz: 20.0               # low-pass of the measured voltage
  timeout: 0.5                  # [s] older reading: no compensation (scale 1)
  max_scale: 1.4                # bound of the compensation
  low_voltage: 10.5             # [V] bus under load (3.5 V per cell, 3S) ...
  low_voltage_time: 2.0         # [s] ... this long: LANDING
  supply_loss_hold: 10.0        # [s] tether supply away this long: LANDING on the backup battery
  expect_state: true            # no power/state for 2 s: a diagnostic warning
# Who may command the vehicle (docs/security.md). Node names, space-separated, relative ones in
# the controller's namespace; "*": any node. Input from another node is refused and counted in
# controller/status rejected_input_count. A ROS 1 node name is what the node claims: this keeps
# a stray `rostopic pub` or a second ground station out, not an attacker on the network.
inputs:
  button_publishers: "button_driver"              # the body button's driver (simulation: quad_sim)
  setpoint_publishers: "mission active_planner"   # in a nodelet manager, its nodelets (the planner) are added
# ~arm (srv/Arm.srv): arming without the body button, one short press per accepted request.
arm_service:
  enabled: false
  confirmation: ""              # the phrase a request must carry (at least 4 characters when enabled); no secret: the parameter server is readable on the network
  min_interval: 5.0             # [s] one request considered per interval, refused ones included
