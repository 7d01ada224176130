<!-- The nodelet manager the onboard nodes load into with nodelets:=true (docs/architecture.md
     "Nodelets"): messages between them, and from a camera driver loaded into it, pass as shared
     pointers, without serialisation or a copy. Each nodelet's callbacks run one at a time on its
     own queue; the workers serve the queues. The VO and the planner run theirs on threads of
     their own (a frame, a planning cycle), and the IMU chain's callbacks take microseconds: one
     worker runs them one after another, where more workers hand messages between threads, a
     wake-up each (at 400 Hz, about a tenth of the manager's CPU). -->
<launch>
  <arg name="name" default="onboard_manager"/>
  <arg name="threads" default="1" doc="worker threads (nodelet's num_worker_threads)"/>
  <node pkg="nodelet" type="nodelet" name="$(arg name)" args="manager" output="screen" required="true">
    <param name="num_worker_threads" value="$(arg threads)"/>
  </node>
</launch>
