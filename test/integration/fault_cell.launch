<!-- One cell of the fault matrix (scripts/fault_matrix.py, docs/reliability.md): sim_flight on
     a fault scenario (config/sim_scenarios/faults/BASE_FAULT.yaml) with the base's mission, its
     flight report, and fault_check.py watching every output topic for non-finite numbers and
     every node for a crash or a restart. -->
<launch>
  <arg name="scenario" doc="faults/BASE_FAULT"/>
  <arg name="mission" doc="hover or square: the base's mission"/>
  <arg name="vo" default="emulated"/>
  <arg name="seed" default="1"/>
  <arg name="report" doc="flight report (YAML) path"/>
  <arg name="result" doc="fault_check findings (YAML) path"/>
  <include file="$(find monoquad)/launch/sim_flight.launch">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="mission" value="$(arg mission)"/>
    <arg name="vo" value="$(arg vo)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="estimator" value="full"/>
    <arg name="report" value="$(arg report)"/>
    <arg name="expect_extra" value="fault_check"/>
  </include>
  <node pkg="monoquad" type="fault_check.py" name="fault_check" output="screen">
    <param name="result_path" value="$(arg result)"/>
  </node>
</launch>
