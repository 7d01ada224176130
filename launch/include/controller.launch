<!-- The cascaded controller and flight state machine (docs/control.md). In: /imu/data, /odom,
     /setpoint, /fusion/state, /button; out: /motor_command (one per /imu/data),
     /controller/status, /controller/debug. -->
<launch>
  <arg name="config" default="$(find monoquad)/config/controller.yaml" doc="gains and limits"/>
  <arg name="urdf_path" default="$(find monoquad)/config/airframe.urdf"/>
  <arg name="propulsion_path" default="$(find monoquad)/config/propulsion.yaml"/>
  <arg name="debug_decimation" default="4" doc="publish /controller/debug every N-th IMU step (0: off)"/>
  <arg name="manager" default="" doc="nodelet manager to load the node into (docs/architecture.md &quot;Nodelets&quot;); empty: its own process"/>
  <node pkg="$(eval 'nodelet' if manager else 'monoquad')" type="$(eval 'nodelet' if manager else 'controller')"
        args="$(eval 'load monoquad/controller ' + manager if manager else '')" name="controller" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="urdf_path" value="$(arg urdf_path)"/>
    <param name="propulsion_path" value="$(arg propulsion_path)"/>
    <param name="debug_decimation" value="$(arg debug_decimation)"/>
  </node>
</launch>
