<!-- The estimator chain replaced by the simulator's truth (estimator:=ground_truth). -->
<launch>
  <node pkg="monoquad" type="ground_truth_estimator" name="ground_truth_estimator" output="screen">
    <rosparam command="load" file="$(find monoquad)/config/ground_truth_estimator.yaml"/>
  </node>
</launch>
