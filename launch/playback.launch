<!-- Replays a recorded flight (sim_flight/sim_estimation bag:=...) in rviz: trajectory,
     estimate vs truth, map points, uncertainty.  roslaunch monoquad playback.launch bag:=/path/flight.bag -->
<launch>
  <arg name="bag"/>
  <arg name="rate" default="1.0"/>
  <arg name="gui" default="true"/>
  <param name="/use_sim_time" value="true"/>
  <param name="robot_description" textfile="$(find monoquad)/config/airframe.urdf"/>
  <node pkg="rosbag" type="play" name="player" required="true" args="--clock -r $(arg rate) $(arg bag)"/>
  <node pkg="monoquad" type="trajectory_visualizer.py" name="trajectory_visualizer"/>
  <node if="$(arg gui)" pkg="rviz" type="rviz" name="rviz" args="-d $(find monoquad)/config/monoquad.rviz"/>
</launch>
