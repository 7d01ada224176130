<!-- Records everything a replay (playback.launch) and the flight report need. Nothing if bag is empty.
     No /clock: rosbag play makes its own from the recorded times (two clocks make TF jump back).
     lockstep_recorder.py, not rosbag record: its 100-message queue per topic dropped IMU samples
     under load. It writes BAG.active (renamed to BAG when closed) and closes its chunk every
     second: a killed recorder loses at most that, and `rosbag reindex BAG.active` makes the
     rest playable (docs/user_guide.md "A bag cut short"). No split: one bag per flight. A bag stores topic names as given, so they are absolute: `prefix` is the stack's
     namespace (/uav1/ inside <group ns="uav1">); TF, /diagnostics and /rosout are global.
     vo/image (the camera frame with its tracked features, bgr8: about 0.9 MB a frame, 36 MB/s at
     40 Hz before compression) only with images true or MONOQUAD_RECORD_IMAGES=true in the
     environment; planner/markers (published only while someone listens) always. /diagnostics
     carries each node's CPU time (cpu_time [s], cpu [%]), which the flight report sums up.
     With flow true also the flow sensors and the flow node (flow_camera/image_raw: 64 x 64 mono8
     at 100 Hz, 0.4 MB/s; range, flow/twist, flow/status): what flow_compare needs (docs/flow.md). -->
<launch>
  <arg name="bag" default=""/>
  <arg name="prefix" default="/" doc="namespace of the recorded stack, with both slashes"/>
  <arg name="images" default="$(optenv MONOQUAD_RECORD_IMAGES false)" doc="also record vo/image (big)"/>
  <arg name="flow" default="false" doc="also the flow camera, range and flow node topics"/>
  <arg name="machine" default="" doc="the &lt;machine&gt; the recorder runs on (onboard.launch: the ground laptop); empty: this one"/>
  <arg name="image_topics" value="$(eval prefix + 'vo/image' if str(images).lower() == 'true' else '')"/>
  <arg name="flow_topics" value="$(eval prefix + 'flow_camera/image_raw ' + prefix + 'flow_camera/camera_info ' + prefix + 'range ' + prefix + 'flow/twist ' + prefix + 'flow/status' if str(flow).lower() == 'true' else '')"/>
  <node unless="$(eval bag == '')" machine="$(arg machine)" pkg="monoquad" type="lockstep_recorder.py" name="recorder"
        args="$(arg bag) /tf /tf_static $(arg prefix)imu/data_raw $(arg prefix)imu/data $(arg prefix)ground_truth/odom $(arg prefix)odom
              $(arg prefix)vo/pose $(arg prefix)vo/status $(arg prefix)vo/map $(arg prefix)vo/points $(arg prefix)fusion/state $(arg prefix)setpoint $(arg prefix)goal
              $(arg prefix)motor_command $(arg prefix)controller/status $(arg prefix)controller/debug $(arg prefix)planner/status $(arg prefix)planner/markers $(arg prefix)button
              $(arg prefix)sim/contact $(arg prefix)power/state $(arg prefix)camera/camera_info $(arg prefix)flight/report /diagnostics /rosout $(arg image_topics) $(arg flow_topics)"/>
</launch>
