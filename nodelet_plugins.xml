<!-- The onboard nodes as nodelets (library monoquad_nodelets, docs/architecture.md "Nodelets"):
     onboard.launch and sim_flight.launch load them into one manager with nodelets:=true. -->
<library path="lib/libmonoquad_nodelets">
  <class name="monoquad/vo" type="monoquad::ros_nodes::VoNodelet" base_class_type="nodelet::Nodelet">
    <description>The semi-direct monocular VO (src/nodes/vo.cpp).</description>
  </class>
  <class name="monoquad/attitude_filter" type="monoquad::ros_nodes::AttitudeFilterNodelet" base_class_type="nodelet::Nodelet">
    <description>The attitude filter (src/nodes/attitude_filter.cpp).</description>
  </class>
  <class name="monoquad/position_fuser" type="monoquad::ros_nodes::PositionFuserNodelet" base_class_type="nodelet::Nodelet">
    <description>The position fuser (src/nodes/position_fuser.cpp).</description>
  </class>
  <class name="monoquad/controller" type="monoquad::ros_nodes::ControllerNodelet" base_class_type="nodelet::Nodelet">
    <description>The controller and flight state machine (src/nodes/controller.cpp).</description>
  </class>
  <class name="monoquad/active_planner" type="monoquad::ros_nodes::ActivePlannerNodelet" base_class_type="nodelet::Nodelet">
    <description>The active-SLAM planner (src/nodes/active_planner.cpp).</description>
  </class>
  <class name="monoquad/flow" type="monoquad::ros_nodes::FlowNodelet" base_class_type="nodelet::Nodelet">
    <description>The optical-flow velocity (src/nodes/flow.cpp).</description>
  </class>
</library>
