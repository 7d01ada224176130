<!-- Active-SLAM planner (docs/planning.md). In: goal, odom, vo/map, vo/status, fusion/state
     (and motor_command as the tick with lockstep:=true); out: setpoint, planner/status, planner/markers. -->
<launch>
  <arg name="config" default="$(find monoquad)/config/active_planner.yaml"/>
  <arg name="active" default="true" doc="false: the goal passed through as a minimum-jerk setpoint"/>
  <arg name="camera_file" default="$(find monoquad)/config/camera.yaml" doc="camera calibration YAML (width, height, distortion_model, K, D as config/camera.yaml) the planner predicts the view with"/>
  <arg name="lockstep" default="false" doc="true in the simulator's lockstep (realtime:=false): inputs consumed in stamp order on motor_command's ticks, each acknowledged"/>
  <arg name="manager" default="" doc="nodelet manager to load the node into (docs/architecture.md &quot;Nodelets&quot;); empty: its own process"/>
  <node pkg="$(eval 'nodelet' if manager else 'monoquad')" type="$(eval 'nodelet' if manager else 'active_planner')"
        args="$(eval 'load monoquad/active_planner ' + manager if manager else '')" name="active_planner" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="active" value="$(arg active)"/>
    <param name="camera_file" value="$(arg camera_file)"/>
    <param name="lockstep" value="$(arg lockstep)"/>
  </node>
</launch>
