<!-- The cascaded controller and flight state machine (docs/control.md). In: /imu/data, /odom,
     /setpoint, /fusion/state, /button (each from its allowed publishers only); out: /motor_command (one per /imu/data),
     /controller/status, /controller/debug. -->
<launch>
  <arg name="config" default="$(find monoquad)/config/controller.yaml" doc="gains and limits"/>
  <arg name="urdf_path" default="$(find monoquad)/config/airframe.urdf"/>
  <arg name="propulsion_path" default="$(find monoquad)/config/propulsion.yaml"/>
  <arg name="debug_decimation" default="4" doc="publish /controller/debug every N-th IMU step (0: off)"/>
  <arg name="button_publishers" default="" doc="node(s) the button is taken from, space-separated (docs/security.md); empty: the config's (button_driver)"/>
  <arg name="setpoint_publishers" default="" doc="node(s) setpoint is taken from; empty: the config's (mission active_planner)"/>
  <arg name="manager" default="" doc="nodelet manager to load the node into (docs/architecture.md &quot;Nodelets&quot;); empty: its own process"/>
  <node pkg="$(eval 'nodelet' if manager else 'monoquad')" type="$(eval 'nodelet' if manager else 'controller')"
        args="$(eval 'load monoquad/controller ' + manager if manager else '')" name="controller" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="urdf_path" value="$(arg urdf_path)"/>
    <param name="propulsion_path" value="$(arg propulsion_path)"/>
    <param name="debug_decimation" value="$(arg debug_decimation)"/>
    <param if="$(eval button_publishers != '')" name="inputs/button_publishers" value="$(arg button_publishers)"/>
    <param if="$(eval setpoint_publishers != '')" name="inputs/setpoint_publishers" value="$(arg setpoint_publishers)"/>
  </node>
</launch>
