<!-- The whole stack closed loop on the simulator. Ends by itself when the scenario ends.
     roslaunch monoquad sim_flight.launch scenario:=square estimator:=full vo:=real -->
<launch>
  <arg name="scenario" default="hover" doc="hover, square, circle, figure8, disturbance, vo_dropout, low_contrast, dead_imu_nan, dead_imu_stall, tether_hover, tether_square, tether_supply_loss, battery_hover (docs/power.md), low_takeoff (flow:=true flow_takeoff:=true, docs/flow.md), soak (30.5 min, scripts/soak.py); fault cells: config/sim_scenarios/faults/ via test/integration/fault_cell.launch"/>
  <arg name="world" default="" doc="world YAML; empty: the scenario's own"/>
  <arg name="camera" default="default" doc="camera profile: default (config/camera.yaml) or realistic (config/camera_realistic.yaml: docs/sim_camera.md)"/>
  <arg name="active" default="false" doc="active-SLAM planner (docs/planning.md) between mission (goals) and controller"/>
  <arg name="seed" default="1"/>
  <arg name="mission" default="" doc="config/missions/NAME.yaml; empty: the scenario's own"/>
  <arg name="mission_name" value="$(eval mission or scenario)"/>
  <arg name="duration" default="0" doc="[s] sim time; 0: the scenario's own"/>
  <arg name="gui" default="false" doc="rviz"/>
  <arg name="bag" default="" doc="record everything a replay needs to this .bag path"/>
  <arg name="record_speed" default="1.0" doc="with bag: the lockstep at most this x real time, so that rosbag record keeps every message"/>
  <arg name="realtime" default="false" doc="false: lockstep, as fast as the CPU allows"/>
  <arg name="vo" default="real" doc="real (the VO node, launch/include/vo.launch) or emulated (vo_emulator: fast estimator and controller tests)"/>
  <arg name="estimator" default="full" doc="full (attitude_filter + position_fuser) or ground_truth"/>
  <arg name="report" default="" doc="write the flight figures (YAML) to this path"/>
  <arg name="expect_extra" default="" doc="more node names the simulator waits for before its clock starts (a test's checker, so it sees the whole flight)"/>
  <arg name="flow" default="false" doc="true: the simulator's flow sensors (sonar, flow camera) and the flow node, fused by the position fuser (docs/flow.md)"/>
  <arg name="flow_takeoff" default="false" doc="with flow: close-to-ground take-off and landing (docs/flow.md): the fuser starts on flow and range before the VO (position_fuser flow/start_without_vo), the range finder reaches down to 5 cm (config/flow_sensors_low.yaml)"/>
  <arg name="nodelets" default="false" doc="true: vo, attitude_filter, position_fuser, controller and active_planner as nodelets in one manager (docs/architecture.md &quot;Nodelets&quot;); false: each its own process"/>
  <arg name="manager" value="$(eval 'onboard_manager' if str(nodelets).lower() == 'true' else '')"/>

  <param name="/use_sim_time" value="true"/>
  <param name="robot_description" textfile="$(find monoquad)/config/airframe.urdf"/>
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>
  <include if="$(arg nodelets)" file="$(find monoquad)/launch/include/nodelet_manager.launch">
    <arg name="name" value="$(arg manager)"/>
  </include>

  <include file="$(find monoquad)/launch/include/quad_sim.launch">
    <arg name="scenario_file" value="$(find monoquad)/config/sim_scenarios/$(arg scenario).yaml"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="duration" value="$(arg duration)"/>
    <arg name="camera" value="$(arg camera)"/>
    <arg name="realtime" value="$(arg realtime)"/>
    <arg name="max_speed" value="$(eval 0 if bag == '' else record_speed)"/>
    <arg name="render" value="$(eval vo == 'real')"/>
    <arg name="expect_vo" value="true"/>
    <arg name="expect_command" value="true"/>
    <arg name="flow_sensors" value="$(arg flow)"/>
    <arg name="flow_sensors_overrides" value="$(eval find('monoquad') + '/config/flow_sensors_low.yaml' if str(flow_takeoff).lower() == 'true' else '')"/>
    <arg name="expect_nodes" value="$(eval 'controller mission flight_monitor robot_state_publisher ' + ('attitude_filter position_fuser' if estimator == 'full' else 'ground_truth_estimator') + ('' if bag == '' else ' recorder') + (' active_planner' if str(active).lower() == 'true' else '') + (' flow' if str(flow).lower() == 'true' else '') + ' ' + expect_extra)"/>
  </include>

  <include if="$(eval vo == 'emulated')" file="$(find monoquad)/launch/include/vo_emulator.launch">
    <arg name="scenario_file" value="$(find monoquad)/config/sim_scenarios/$(arg scenario).yaml"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>
  <include if="$(eval vo == 'real')" file="$(find monoquad)/launch/include/vo.launch">
    <arg name="lockstep" value="$(eval str(realtime).lower() != 'true')"/>
    <arg name="manager" value="$(arg manager)"/>
  </include>

  <group if="$(eval estimator == 'full')">
    <include file="$(find monoquad)/launch/include/attitude_filter.launch">
      <arg name="manager" value="$(arg manager)"/>
    </include>
    <include file="$(find monoquad)/launch/include/position_fuser.launch">
      <arg name="manager" value="$(arg manager)"/>
    </include>
  </group>
  <param if="$(arg flow_takeoff)" name="position_fuser/flow/start_without_vo" value="true"/>
  <!-- Lockstep: a flow sample fused two IMU samples after the tick that released it, the same
       sample whatever the load (docs/architecture.md "Time and lockstep"): half the 10 ms frame
       interval + the flow node's latency (2.5 ms, below) + 2 x 2.5 ms; frame stamp + 7.5 ms,
       the sample the flow went in at before, when it came in time. Not with flow_takeoff:
       flight_low_takeoff_flow then crashed (docs/flow.md "Lockstep"): flow on arrival, 5 ms. -->
  <param if="$(eval str(flow).lower() == 'true' and str(flow_takeoff).lower() != 'true' and str(realtime).lower() != 'true')"
         name="position_fuser/flow/apply_delay" value="0.0125" type="double"/>
  <!-- The same for the VO emulator's poses and statuses: its 20 ms latency + 2 x 2.5 ms (not with
       flow_takeoff either: that run as before the session). -->
  <param if="$(eval vo == 'emulated' and str(flow_takeoff).lower() != 'true' and str(realtime).lower() != 'true')"
         name="position_fuser/vo_apply_delay" value="0.025" type="double"/>
  <include if="$(arg flow)" file="$(find monoquad)/launch/include/flow.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="lockstep" value="$(eval str(realtime).lower() != 'true')"/>
    <arg name="latency" value="$(eval 0.005 if str(flow_takeoff).lower() == 'true' else 0.0025)"/>
  </include>
  <include if="$(eval estimator == 'ground_truth')" file="$(find monoquad)/launch/include/ground_truth_estimator.launch"/>

  <include file="$(find monoquad)/launch/include/controller.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="button_publishers" value="quad_sim"/>  <!-- the simulator presses the body button -->
  </include>
  <include file="$(find monoquad)/launch/include/mission.launch">
    <arg name="mission_file" value="$(find monoquad)/config/missions/$(arg mission_name).yaml"/>
  </include>
  <param name="mission/goal_output" value="$(arg active)"/>
  <include if="$(arg active)" file="$(find monoquad)/launch/include/planner.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="lockstep" value="$(eval str(realtime).lower() != 'true')"/>
  </include>

  <node pkg="monoquad" type="flight_monitor.py" name="flight_monitor" output="screen">
    <rosparam command="load" file="$(find monoquad)/config/sim_scenarios/$(arg scenario).yaml" ns="scenario"/>
    <param name="report_path" value="$(arg report)"/>
    <param name="duration" value="$(arg duration)"/>
  </node>

  <include file="$(find monoquad)/launch/include/record.launch">
    <arg name="bag" value="$(arg bag)"/>
    <arg name="flow" value="$(arg flow)"/>
  </include>
  <node if="$(arg gui)" pkg="monoquad" type="trajectory_visualizer.py" name="trajectory_visualizer"/>
  <node if="$(arg gui)" pkg="rviz" type="rviz" name="rviz" args="-d $(find monoquad)/config/monoquad.rviz"/>
</launch>
