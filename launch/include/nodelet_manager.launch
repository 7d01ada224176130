<!-- The nodelet manager the onboard nodes load into with nodelets:=true (docs/architecture.md
     "Nodelets"): messages between them, and from a camera driver loaded into it, pass as shared
     pointers, without serialisation or a copy. Each nodelet's callbacks run one at a time on its
     own queue; the workers serve the queues: more than the nodes that can be busy at once (the
     VO on a frame, the planner on a cycle, the IMU chain) keeps the IMU chain from waiting. -->
<launch>
  <arg name="name" default="onboard_manager"/>
  <arg name="threads" default="4" doc="worker threads (nodelet's num_worker_threads)"/>
  <node pkg="nodelet" type="nodelet" name="$(arg name)" args="manager" output="screen" required="true">
    <param name="num_worker_threads" value="$(arg threads)"/>
  </node>
</launch>
