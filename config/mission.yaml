# Mission node (src/nodes/mission.cpp). The script itself is config/missions/<scenario>.yaml,
# passed as mission_file by launch/include/mission.launch.
rate: 50.0        # [Hz] /setpoint rate, clocked by /odom stamps
frames:
  world: world    # frame_id of /setpoint (the estimator's world frame)
