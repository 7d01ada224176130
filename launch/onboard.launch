<!-- The nodes that run on the vehicle (Odroid-class board), on the real sensor topics:
     imu/data_raw from the IMU driver, camera/image_raw + camera/camera_info from the camera
     driver, button from the body push-button, motor_command to the ESC bridge.
     roslaunch monoquad onboard.launch bag:=/data/flight.bag
     With nodelets:=true (the default) vo, attitude_filter, position_fuser, controller and the
     planner run as nodelets in one manager (docs/architecture.md "Nodelets"); a camera driver
     nodelet given as camera_nodelet joins them, so the images reach the VO without a copy.
     ground_address moves the recorder and rviz to a ground laptop over the ROS network
     (docs/user_guide.md "On the vehicle over the ROS network"); by default all runs here.
     The network (docs/security.md): the vehicle's nodes bind to `ip` only, loopback unless the
     user names an address (ip:=, or ROS_IP / ROS_HOSTNAME in the environment); network_check.py
     warns at start when the graph is reachable from off the vehicle without that. The button
     is taken from button_driver only, setpoints from the mission / planner only. -->
<launch>
  <!-- The network (docs/security.md). ROS_HOSTNAME wins over ROS_IP in ROS, so both are set. -->
  <arg name="ip" default="$(eval optenv('ROS_HOSTNAME', optenv('ROS_IP', '127.0.0.1')))" doc="address (or host name) the vehicle's nodes bind to and advertise: loopback by default; the vehicle's address on its private network for a ground laptop"/>
  <arg name="button_driver" default="button_driver" doc="node name(s) of the body button's driver: /button from any other node is refused"/>
  <arg name="setpoint_publishers" default="" doc="node(s) /setpoint is taken from, space-separated (your own setpoint node without mission:=); empty: the controller config's (mission active_planner)"/>
  <env name="ROS_IP" value="$(arg ip)"/>
  <env name="ROS_HOSTNAME" value="$(arg ip)"/>

  <arg name="bag" default="" doc="record the flight to this path (empty: no recording); on the ground laptop with ground_address"/>
  <arg name="mission" default="" doc="mission YAML; empty: no mission node (setpoints from /setpoint)"/>
  <arg name="vo" default="true" doc="true: the VO node (launch/include/vo.launch); false: without it (no vo/pose: the fuser waits, no odom)"/>
  <arg name="flow" default="false" doc="true: the optical-flow node (docs/flow.md) on flow_camera/* and range, fused by the position fuser"/>
  <arg name="active" default="false" doc="active-SLAM planner (docs/planning.md) between mission (goals) and controller"/>
  <arg name="gui" default="false" doc="rviz (on the ground laptop with ground_address)"/>
  <arg name="power_monitor" default="" doc="power_monitor's YAML (config/power_monitor.yaml: the power module's ADC files, docs/power.md); empty: another node publishes power/state (or none: the controller warns)"/>

  <!-- Sensor topics and calibration: the drivers' names are remapped onto DESIGN.md's. -->
  <arg name="camera_topic" default="camera/image_raw" doc="the camera driver's image topic"/>
  <arg name="camera_info_topic" default="camera/camera_info" doc="the camera driver's CameraInfo topic (the VO's intrinsics)"/>
  <arg name="imu_topic" default="imu/data_raw" doc="the IMU driver's sensor_msgs/Imu topic"/>
  <arg name="camera_file" default="$(find monoquad)/config/camera.yaml" doc="the camera calibration YAML (width, height, distortion_model, K, D as config/camera.yaml): the planner's camera model; the VO takes the driver's camera_info"/>

  <!-- Nodelets. -->
  <arg name="nodelets" default="true" doc="true: the onboard nodes as nodelets in one manager; false: each its own process"/>
  <arg name="manager_name" default="onboard_manager" doc="the nodelet manager's node name"/>
  <arg name="manager_threads" default="1" doc="the manager's worker threads"/>
  <arg name="camera_nodelet" default="" doc="a camera driver nodelet type (e.g. PKG/NAME) loaded into the manager as node `camera` (its parameters under /camera); empty: the driver runs on its own"/>
  <arg name="manager" value="$(eval manager_name if str(nodelets).lower() == 'true' else '')"/>

  <!-- The ground laptop (roslaunch starts its nodes over ssh: docs/user_guide.md). -->
  <arg name="ground_address" default="" doc="host name or IP of the ground laptop for the recorder and rviz; empty: they run on the vehicle"/>
  <arg name="ground_user" default="$(optenv USER root)" doc="ssh user on the ground laptop"/>
  <arg name="ground_env_loader" default="$(optenv MONOQUAD_GROUND_ENV_LOADER /opt/ros/monoquad_env.sh)" doc="on the ground laptop: a script that sources its workspace and runs its arguments"/>
  <arg name="ground_machine" value="$(eval 'ground' if ground_address else '')"/>
  <machine if="$(eval ground_address != '')" name="ground" address="$(arg ground_address)" user="$(arg ground_user)"
           env-loader="$(arg ground_env_loader)" default="never"/>
  <node pkg="monoquad" type="network_check.py" name="network_check" output="screen" args="$(arg ip) '$(arg ground_address)'"/>

  <remap from="camera/image_raw" to="$(arg camera_topic)"/>
  <remap from="camera/camera_info" to="$(arg camera_info_topic)"/>
  <remap from="imu/data_raw" to="$(arg imu_topic)"/>

  <param name="robot_description" textfile="$(find monoquad)/config/airframe.urdf"/>
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>
  <include if="$(arg nodelets)" file="$(find monoquad)/launch/include/nodelet_manager.launch">
    <arg name="name" value="$(arg manager)"/>
    <arg name="threads" value="$(arg manager_threads)"/>
  </include>
  <node if="$(eval camera_nodelet != '' and manager != '')" pkg="nodelet" type="nodelet" name="camera"
        args="load $(arg camera_nodelet) $(arg manager)"/>

  <include if="$(arg vo)" file="$(find monoquad)/launch/include/vo.launch">
    <arg name="manager" value="$(arg manager)"/>
  </include>
  <node unless="$(arg vo)" pkg="monoquad" type="launch_notice.py" name="vo_notice" output="screen"
        args="'onboard.launch: no VO node (vo:=false): attitude_filter, position_fuser and controller run on the IMU alone; position_fuser stays WAITING (no odom) until a VO publishes vo/pose'"/>
  <include file="$(find monoquad)/launch/include/attitude_filter.launch">
    <arg name="manager" value="$(arg manager)"/>
  </include>
  <include if="$(arg flow)" file="$(find monoquad)/launch/include/flow.launch">
    <arg name="manager" value="$(arg manager)"/>
  </include>
  <include file="$(find monoquad)/launch/include/position_fuser.launch">
    <arg name="manager" value="$(arg manager)"/>
  </include>
  <include file="$(find monoquad)/launch/include/controller.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="button_publishers" value="$(arg button_driver)"/>
    <arg name="setpoint_publishers" value="$(arg setpoint_publishers)"/>
  </include>
  <node unless="$(eval power_monitor == '')" pkg="monoquad" type="power_monitor" name="power_monitor" output="screen">
    <rosparam command="load" file="$(arg power_monitor)"/>
  </node>
  <include unless="$(eval mission == '')" file="$(find monoquad)/launch/include/mission.launch">
    <arg name="mission_file" value="$(arg mission)"/>
  </include>
  <param if="$(arg active)" name="mission/goal_output" value="true"/>
  <include if="$(arg active)" file="$(find monoquad)/launch/include/planner.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="camera_file" value="$(arg camera_file)"/>
  </include>

  <group>
    <!-- On the ground laptop its own address, not the vehicle's. -->
    <env if="$(eval ground_address != '')" name="ROS_IP" value="$(arg ground_address)"/>
    <env if="$(eval ground_address != '')" name="ROS_HOSTNAME" value="$(arg ground_address)"/>
    <include file="$(find monoquad)/launch/include/record.launch">
      <arg name="bag" value="$(arg bag)"/>
      <arg name="machine" value="$(arg ground_machine)"/>
    </include>
    <node if="$(arg gui)" machine="$(arg ground_machine)" pkg="rviz" type="rviz" name="rviz"
          args="-d $(find monoquad)/config/monoquad.rviz"/>
  </group>
</launch>
