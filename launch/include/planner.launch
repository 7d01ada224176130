<!-- Active-SLAM planner (docs/planning.md). In: goal, odom, vo/map, vo/status, fusion/state
     (and motor_command as the lockstep tick); out: setpoint, planner/status, planner/markers. -->
<launch>
  <arg name="config" default="$(find monoquad)/config/active_planner.yaml"/>
  <arg name="active" default="true" doc="false: the goal passed through as a minimum-jerk setpoint"/>
  <node pkg="monoquad" type="active_planner" name="active_planner" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="active" value="$(arg active)"/>
    <param name="camera_file" value="$(find monoquad)/config/camera.yaml"/>
  </node>
</launch>
