<!-- Position fuser (docs/fusion.md): /imu/data + /vo/pose + /vo/status in; /odom, /fusion/state,
     TF world -> base_link out; /fusion/reset; calls /vo/reset. -->
<launch>
  <arg name="config" default="$(find monoquad)/config/position_fuser.yaml"/>
  <arg name="output" default="screen"/>
  <arg name="publish_tf" default="true"/>
  <arg name="initial_scale" default="10.0"/>
  <node pkg="monoquad" type="position_fuser" name="position_fuser" output="$(arg output)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="publish_tf" value="$(arg publish_tf)"/>
    <param name="initial_scale" value="$(arg initial_scale)"/>
  </node>
</launch>
