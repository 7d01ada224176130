# quad_sim parameters (private namespace; docs/sim.md). The airframe (mass, inertia, rotor
# layout, collision box) comes from config/airframe.urdf and config/propulsion.yaml; the camera
# from config/camera.yaml (loaded under camera/). scenario_file, world, seed, realtime,
# duration and render (false: publish camera_info only) come from the launch arguments.
command_timeout: 0.1          # [s] sim time the last valid /motor_command stays in force
frames:                       # frame ids of what the simulator publishes
  world: world                # ground_truth/odom, sim/contact, TF parent
  body_truth: base_link_gt    # ground_truth/odom child and TF child: the true body pose
  imu: imu                    # imu/data_raw
  camera: camera              # camera/image_raw, camera/camera_info (optical frame)
lockstep:
  timeout: 1.0                # [s] wall: longest wait for any one answer below (counted)
  wait_command: true          # after each IMU sample, wait for the command answering it
  wait_vo: true               # before each frame, wait for the VO status of the previous one
  wait_fusion: true           # after each IMU sample, wait for the /fusion/state answering it
  wait_ack: true              # after each IMU sample, wait for every lockstep/ack node (mission, VO emulator)
startup:
  timeout: 60.0               # [s] wall: longest wait for the expected nodes/publishers
  settle: 1.0                 # [s] wall: then let the rest of the node graph connect
shutdown:
  linger: 0.5                 # [s] wall up after the scenario's end and the reports (the launch ends with this node)
  report_timeout: 60.0        # [s] wall at most, waiting for every sim/report_done publisher's end-of-run report
dynamics:
  rate: 1000                  # [Hz] physics steps
  linear_drag: [0.05, 0.05, 0.10]   # [N/(m/s)] body-axis drag of the frame
  rotor_drag: 0.02            # [1/(m/s)] in-plane rotor drag per newton of thrust
  ground_effect: true         # Cheeseman-Bennett thrust gain below about 2 rotor diameters
  rotor_radius: 0.0635        # [m] 5 inch propellers
  friction: 0.8
  restitution: 0.1
  crash_speed: 2.0            # [m/s] contact faster than this is a crash
  crash_tilt_deg: 60.0        # contact (or tipping) beyond this tilt is a crash
imu:                          # MPU6050 class
  rate: 400                   # [Hz]
  gyro:
    noise_density: 0.005      # [deg/s/sqrt(Hz)]
    bias_random_walk: 0.00229 # [deg/s^2/sqrt(Hz)] (4e-5 rad/s^2/sqrt(Hz))
    turn_on_bias: 0.2         # [deg/s] sigma of the constant bias drawn at start
    scale_factor: 0.0         # sigma of the relative scale error per axis
    misalignment_deg: 0.0     # sigma of each cross-axis term
    range: 1000.0             # [deg/s] saturation
    bits: 16                  # quantisation over +-range (0 = none)
  accel:
    noise_density: 0.0039227  # [m/s^2/sqrt(Hz)] = 400 ug/sqrt(Hz)
    bias_random_walk: 0.001   # [m/s^3/sqrt(Hz)]
    turn_on_bias: 0.05        # [m/s^2] sigma
    scale_factor: 0.0
    misalignment_deg: 0.0
    range: 78.4532            # [m/s^2] = 8 g
    bits: 16
