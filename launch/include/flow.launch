<!-- Optical-flow velocity (docs/flow.md): flow_camera/* + imu/data + range -> flow/twist, flow/status. -->
<launch>
  <arg name="params" default="$(find monoquad)/config/flow.yaml"/>
  <arg name="output" default="log"/>
  <!-- true in the simulator's lockstep (realtime:=false): outputs released on the estimator's
       tick at frame stamp + latency, so a run depends on its seed only; false on the vehicle
       and in real-time runs: outputs at once. -->
  <arg name="lockstep" default="false"/>
  <arg name="latency" default="0.005" doc="[s] with lockstep: frame stamp to release (below the frame period)"/>
  <arg name="manager" default="" doc="nodelet manager to load the node into (docs/architecture.md &quot;Nodelets&quot;); empty: its own process"/>
  <node pkg="$(eval 'nodelet' if manager else 'monoquad')" type="$(eval 'nodelet' if manager else 'flow')"
        args="$(eval 'load monoquad/flow ' + manager if manager else '')"
        name="flow" output="$(arg output)" required="true">
    <rosparam command="load" file="$(arg params)"/>
    <param if="$(arg lockstep)" name="lockstep/latency" value="$(arg latency)" type="double"/>
  </node>
</launch>
