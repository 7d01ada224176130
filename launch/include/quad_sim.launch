<!-- The simulator node (docs/sim.md). Required: the run ends when the scenario does. -->
<launch>
  <arg name="scenario_file" doc="config/sim_scenarios/NAME.yaml (absolute path)"/>
  <arg name="world" default="" doc="world YAML; empty: the scenario's own"/>
  <arg name="camera" default="default" doc="camera profile NAME: default = config/camera.yaml, else config/camera_NAME.yaml (realistic)"/>
  <arg name="seed" default="1"/>
  <arg name="duration" default="0" doc="[s] sim time; 0: the scenario's own"/>
  <arg name="realtime" default="false" doc="true: wall-clock pacing; false: lockstep"/>
  <arg name="max_speed" default="0" doc="lockstep at most this x real time (0: as fast as possible)"/>
  <arg name="render" default="true" doc="false: camera_info only (VO emulator runs)"/>
  <arg name="flow_sensors" default="false" doc="true: also the sonar (range) and the flow camera (flow_camera/*), config/flow_sensors.yaml"/>
  <arg name="flow_sensors_overrides" default="" doc="a YAML loaded over config/flow_sensors.yaml (e.g. config/flow_sensors_low.yaml); empty: none"/>
  <arg name="expect_command" default="false" doc="wait at start for a /motor_command publisher"/>
  <arg name="expect_vo" default="false" doc="wait at start for a /vo/status publisher"/>
  <arg name="expect_nodes" default="" doc="space-separated node names to wait for before time starts"/>
  <node pkg="monoquad" type="quad_sim" name="quad_sim" output="screen" required="true">
    <rosparam command="load" file="$(find monoquad)/config/quad_sim.yaml"/>
    <rosparam command="load" file="$(find monoquad)/config/power.yaml"/>
    <rosparam command="load" ns="camera"
              file="$(eval find('monoquad') + '/config/camera' + ('' if camera == 'default' else '_' + camera) + '.yaml')"/>
    <rosparam command="load" ns="flow_sensors" file="$(find monoquad)/config/flow_sensors.yaml"/>
    <rosparam if="$(eval flow_sensors_overrides != '')" command="load" ns="flow_sensors" file="$(arg flow_sensors_overrides)"/>
    <param name="flow_sensors/enabled" value="$(arg flow_sensors)"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="world" value="$(arg world)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="duration" value="$(arg duration)" type="double"/>
    <param name="realtime" value="$(arg realtime)"/>
    <param name="max_speed" value="$(arg max_speed)" type="double"/>
    <param name="render" value="$(arg render)"/>
    <param name="startup/expect_command" value="$(arg expect_command)"/>
    <param name="startup/expect_vo" value="$(arg expect_vo)"/>
    <param name="startup/expect_nodes" value="$(arg expect_nodes)"/>
  </node>
</launch>
