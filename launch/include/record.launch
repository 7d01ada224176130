<!-- Records everything a replay (playback.launch) and the flight report need. Nothing if bag is empty.
     No /clock: rosbag play makes its own from the recorded times (two clocks make TF jump back).
     The stack's topics are relative (recorded from the launch's namespace, e.g. /uav1/odom); TF,
     /diagnostics and /rosout are global. -->
<launch>
  <arg name="bag" default=""/>
  <node unless="$(eval bag == '')" pkg="rosbag" type="record" name="recorder"
        args="-O $(arg bag) --lz4 /tf /tf_static imu/data_raw imu/data ground_truth/odom odom
              vo/pose vo/status vo/map vo/points fusion/state setpoint goal motor_command
              controller/status controller/debug planner/status button sim/contact camera/camera_info
              flight/report /diagnostics /rosout"/>
</launch>
