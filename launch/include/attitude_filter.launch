<!-- Attitude filter (docs/attitude.md): /imu/data_raw + /vo/pose + /vo/status -> /imu/data. -->
<launch>
  <arg name="params" default="$(find monoquad)/config/attitude_filter.yaml"/>
  <!-- config/attitude_filter.yaml owns every value; these override it only when given. -->
  <arg name="publish_tf" default="" doc="true/false; empty: the YAML's"/>
  <arg name="vision" default="" doc="true/false (vision/enabled); empty: the YAML's"/>
  <arg name="output" default="log"/>
  <arg name="manager" default="" doc="nodelet manager to load the node into (docs/architecture.md &quot;Nodelets&quot;); empty: its own process"/>
  <node pkg="$(eval 'nodelet' if manager else 'monoquad')" type="$(eval 'nodelet' if manager else 'attitude_filter')"
        args="$(eval 'load monoquad/attitude_filter ' + manager if manager else '')"
        name="attitude_filter" output="$(arg output)" required="true">
    <rosparam command="load" file="$(arg params)"/>
    <param if="$(eval publish_tf != '')" name="publish_tf" value="$(arg publish_tf)"/>
    <param if="$(eval vision != '')" name="vision/enabled" value="$(arg vision)"/>
  </node>
</launch>
