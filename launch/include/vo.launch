<!-- The semi-direct monocular VO (docs/vo.md): camera/image_raw, camera/camera_info and imu/data
     in; vo/pose, vo/status, vo/map, vo/points, vo/image and vo/reset out, as DESIGN.md fixes them
     (the same as the simulator's vo_emulator). config/vo.yaml owns every parameter. -->
<launch>
  <arg name="config" default="$(find monoquad)/config/vo.yaml"/>
  <!-- true in the simulator's lockstep (realtime:=false): outputs released on the estimator's
       tick at image stamp + latency and the depth filter inline, so a run depends on its seed
       only; false on the vehicle and in real-time runs: outputs at once, mapping in its thread. -->
  <arg name="lockstep" default="false"/>
  <arg name="latency" default="0.02" doc="[s] with lockstep: image stamp to release (below the frame period)"/>
  <arg name="mapping_thread" default="" doc="true/false; empty: the YAML's (lockstep: false)"/>
  <arg name="manager" default="" doc="nodelet manager to load the node into (docs/architecture.md &quot;Nodelets&quot;); empty: its own process"/>
  <node pkg="$(eval 'nodelet' if manager else 'monoquad')" type="$(eval 'nodelet' if manager else 'vo')"
        args="$(eval 'load monoquad/vo ' + manager if manager else '')" name="vo" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param if="$(arg lockstep)" name="lockstep/latency" value="$(arg latency)" type="double"/>
    <param if="$(eval mapping_thread != '')" name="map/mapping_thread" value="$(arg mapping_thread)"/>
    <param if="$(arg lockstep)" name="map/mapping_thread" value="false"/>
  </node>
</launch>
