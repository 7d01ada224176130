<!-- Setpoint script player (docs/control.md): waits for POSITION_HOLD on /controller/status,
     then publishes /setpoint relative to the hold point; /mission/status (std_msgs/String,
     latched) says "finished <name>" when the script ends. -->
<launch>
  <arg name="mission_file" default="$(find monoquad)/config/missions/hover.yaml"/>
  <node pkg="monoquad" type="mission" name="mission" output="screen">
    <rosparam command="load" file="$(find monoquad)/config/mission.yaml"/>
    <param name="mission_file" value="$(arg mission_file)"/>
  </node>
</launch>
