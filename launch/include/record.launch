<!-- Records everything a replay (playback.launch) and the flight report need. Nothing if bag is empty. -->
<launch>
  <arg name="bag" default=""/>
  <node unless="$(eval bag == '')" pkg="rosbag" type="record" name="recorder"
        args="-O $(arg bag) --lz4 /clock /tf /tf_static /imu/data_raw /imu/data /ground_truth/odom /odom
              /vo/pose /vo/status /vo/map /vo/points /fusion/state /setpoint /goal /motor_command
              /controller/status /controller/debug /planner/status /button /sim/contact /camera/camera_info
              /flight/report /diagnostics /rosout"/>
</launch>
