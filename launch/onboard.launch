<!-- The nodes that run on the vehicle (Odroid-class board), on the real sensor topics:
     /imu/data_raw from the IMU driver, /camera/image_raw + /camera/camera_info from the camera
     driver, /button from the body push-button, /motor_command to the ESC bridge.
     roslaunch monoquad onboard.launch bag:=/data/flight.bag -->
<launch>
  <arg name="bag" default="" doc="record the flight to this path (empty: no recording)"/>
  <arg name="mission" default="" doc="mission YAML; empty: no mission node (setpoints from /setpoint)"/>
  <arg name="vo" default="true" doc="true: the VO node (launch/include/vo.launch); false: without it (no vo/pose: the fuser waits, no odom)"/>
  <param name="robot_description" textfile="$(find monoquad)/config/airframe.urdf"/>
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>
  <include if="$(arg vo)" file="$(find monoquad)/launch/include/vo.launch"/>
  <node unless="$(arg vo)" pkg="monoquad" type="launch_notice.py" name="vo_notice" output="screen"
        args="'onboard.launch: no VO node (vo:=false): attitude_filter, position_fuser and controller run on the IMU alone; position_fuser stays WAITING (no odom) until a VO publishes vo/pose'"/>
  <include file="$(find monoquad)/launch/include/attitude_filter.launch"/>
  <include file="$(find monoquad)/launch/include/position_fuser.launch"/>
  <include file="$(find monoquad)/launch/include/controller.launch"/>
  <include unless="$(eval mission == '')" file="$(find monoquad)/launch/include/mission.launch">
    <arg name="mission_file" value="$(arg mission)"/>
  </include>
  <include file="$(find monoquad)/launch/include/record.launch">
    <arg name="bag" value="$(arg bag)"/>
  </include>
</launch>
