<!-- Attitude filter (docs/attitude.md): /imu/data_raw + /vo/pose + /vo/status -> /imu/data. -->
<launch>
  <arg name="params" default="$(find monoquad)/config/attitude_filter.yaml"/>
  <arg name="publish_tf" default="false"/>
  <arg name="vision" default="true"/>
  <arg name="output" default="log"/>
  <node pkg="monoquad" type="attitude_filter" name="attitude_filter" output="$(arg output)" required="true">
    <rosparam command="load" file="$(arg params)"/>
    <param name="publish_tf" value="$(arg publish_tf)"/>
    <param name="vision/enabled" value="$(arg vision)"/>
  </node>
</launch>
