<!-- The simulator moves the vehicle along a prescribed hand-held-style trajectory (thesis 4.6)
     with the estimators running and no controller. Ends by itself.
     roslaunch monoquad sim_estimation.launch trajectory:=figure8 -->
<launch>
  <arg name="trajectory" default="figure8" doc="figure8, cube, handheld, spiral, helix"/>
  <arg name="world" default="" doc="world YAML; empty: the scenario's own"/>
  <arg name="camera" default="default" doc="camera profile: default (config/camera.yaml) or realistic (config/camera_realistic.yaml: docs/sim_camera.md)"/>
  <arg name="seed" default="1"/>
  <arg name="duration" default="0" doc="[s] sim time; 0: the scenario's own"/>
  <arg name="bag" default=""/>
  <arg name="record_speed" default="1.0" doc="with bag: the lockstep at most this x real time, so that rosbag record keeps every message"/>
  <arg name="realtime" default="false"/>
  <arg name="vo" default="real" doc="real (the VO node, launch/include/vo.launch) or emulated (vo_emulator: fast estimator and controller tests)"/>
  <arg name="gui" default="false"/>
  <arg name="report" default="" doc="write the estimation figures (YAML) to this path"/>

  <param name="/use_sim_time" value="true"/>
  <param name="robot_description" textfile="$(find monoquad)/config/airframe.urdf"/>
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>

  <include file="$(find monoquad)/launch/include/quad_sim.launch">
    <arg name="scenario_file" value="$(find monoquad)/config/sim_scenarios/estimation_$(arg trajectory).yaml"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="duration" value="$(arg duration)"/>
    <arg name="camera" value="$(arg camera)"/>
    <arg name="realtime" value="$(arg realtime)"/>
    <arg name="max_speed" value="$(eval 0 if bag == '' else record_speed)"/>
    <arg name="render" value="$(eval vo == 'real')"/>
    <arg name="expect_vo" value="true"/>
    <arg name="expect_command" value="false"/>
    <arg name="expect_nodes" value="$(eval 'attitude_filter position_fuser estimation_monitor robot_state_publisher' + ('' if bag == '' else ' recorder'))"/>
  </include>
  <include if="$(eval vo == 'emulated')" file="$(find monoquad)/launch/include/vo_emulator.launch">
    <arg name="scenario_file" value="$(find monoquad)/config/sim_scenarios/estimation_$(arg trajectory).yaml"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>
  <include if="$(eval vo == 'real')" file="$(find monoquad)/launch/include/vo.launch">
    <arg name="lockstep" value="$(eval str(realtime).lower() != 'true')"/>
  </include>
  <include file="$(find monoquad)/launch/include/attitude_filter.launch"/>
  <include file="$(find monoquad)/launch/include/position_fuser.launch"/>

  <node pkg="monoquad" type="estimation_monitor.py" name="estimation_monitor" output="screen">
    <param name="report_path" value="$(arg report)"/>
  </node>
  <include file="$(find monoquad)/launch/include/record.launch">
    <arg name="bag" value="$(arg bag)"/>
  </include>
  <node if="$(arg gui)" pkg="monoquad" type="trajectory_visualizer.py" name="trajectory_visualizer"/>
  <node if="$(arg gui)" pkg="rviz" type="rviz" name="rviz" args="-d $(find monoquad)/config/monoquad.rviz"/>
</launch>
