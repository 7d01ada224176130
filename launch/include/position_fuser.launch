<!-- Position fuser (docs/fusion.md): imu/data + vo/pose + vo/status in; odom, fusion/state,
     TF world -> base_link out; fusion/reset; calls vo/reset. config/position_fuser.yaml owns every
     parameter: an argument overrides it only when given (empty: the YAML's). -->
<launch>
  <arg name="config" default="$(find monoquad)/config/position_fuser.yaml"/>
  <arg name="output" default="screen"/>
  <arg name="publish_tf" default="" doc="true/false; empty: the YAML's"/>
  <arg name="initial_scale" default="" doc="lambda0 [VO units/m]; empty: the YAML's"/>
  <arg name="manager" default="" doc="nodelet manager to load the node into (docs/architecture.md &quot;Nodelets&quot;); empty: its own process"/>
  <node pkg="$(eval 'nodelet' if manager else 'monoquad')" type="$(eval 'nodelet' if manager else 'position_fuser')"
        args="$(eval 'load monoquad/position_fuser ' + manager if manager else '')"
        name="position_fuser" output="$(arg output)">
    <rosparam command="load" file="$(arg config)"/>
    <param if="$(eval publish_tf != '')" name="publish_tf" value="$(arg publish_tf)"/>
    <param if="$(eval initial_scale != '')" name="initial_scale" value="$(arg initial_scale)"/>
  </node>
</launch>
