<!-- Optical-flow velocity (docs/flow.md): flow_camera/* + imu/data + range -> flow/twist, flow/status. -->
<launch>
  <arg name="params" default="$(find monoquad)/config/flow.yaml"/>
  <arg name="output" default="log"/>
  <arg name="manager" default="" doc="nodelet manager to load the node into (docs/architecture.md &quot;Nodelets&quot;); empty: its own process"/>
  <node pkg="$(eval 'nodelet' if manager else 'monoquad')" type="$(eval 'nodelet' if manager else 'flow')"
        args="$(eval 'load monoquad/flow ' + manager if manager else '')"
        name="flow" output="$(arg output)" required="true">
    <rosparam command="load" file="$(arg params)"/>
  </node>
</launch>
