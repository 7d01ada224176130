<!-- VO emulator (docs/vo_emulator.md): /vo/pose, /vo/status, /vo/map, /vo/points and /vo/reset
     from the simulator's ground truth, as the real VO publishes them (vo:=emulated). -->
<launch>
  <!-- world YAML whose feature quality decides where tracking is lost; empty: the scenario's
       own world, and without a scenario the ground is feature-rich everywhere. Relative paths
       are relative to the package. -->
  <arg name="world" default=""/>
  <arg name="scenario_file" default="" doc="config/sim_scenarios/NAME.yaml, for its world"/>
  <arg name="seed" default="1"/>
  <arg name="config" default="$(find monoquad)/config/vo_emulator.yaml"/>
  <!-- optional YAML loaded on top of config (a scenario's dropouts, bad initialisations, ...) -->
  <arg name="overrides" default=""/>
  <!-- optional single overrides; empty keeps the config's value -->
  <arg name="scale" default=""/>
  <arg name="latency" default=""/>
  <arg name="position_sigma" default=""/>
  <arg name="dropout_windows" default=""/>  <!-- e.g. "[15.0, 17.0]" -->
  <node pkg="monoquad" type="vo_emulator" name="vo_emulator" output="screen" required="false">
    <rosparam command="load" file="$(arg config)"/>
    <rosparam if="$(eval overrides != '')" command="load" file="$(arg overrides)"/>
    <param name="world_path" value="$(arg world)"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="seed" value="$(arg seed)" type="int"/>
    <param if="$(eval scale != '')" name="scale/lambda" value="$(arg scale)" type="double"/>
    <param if="$(eval latency != '')" name="latency" value="$(arg latency)" type="double"/>
    <param if="$(eval position_sigma != '')" name="noise/position_sigma" value="$(arg position_sigma)" type="double"/>
    <rosparam if="$(eval dropout_windows != '')" param="dropout/windows" subst_value="true">$(arg dropout_windows)</rosparam>
  </node>
</launch>
