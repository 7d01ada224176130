<!-- Records the attitude filter's inputs and the truth from sim_estimation (docs/attitude.md
     "Reproducing"): test/data/attitude_figure8.bag and the bags of the results tables.
       roslaunch -p 11391 monoquad record_attitude_bag.launch trajectory:=figure8 seed:=1 bag:=/tmp/f8.bag
     Only /imu/data_raw, /vo/pose, /vo/status, /ground_truth/odom, uncompressed, in real time:
     in lockstep (3x faster) the recorder falls behind on a loaded machine and drops IMU samples
     (gaps up to 0.7 s). The IMU bias arguments override config/quad_sim.yaml (0: calibrated).
     Use a port of your own (-p): a second roslaunch on the default port joins another's graph. -->
<launch>
  <arg name="trajectory" default="figure8"/>
  <arg name="seed" default="1"/>
  <arg name="duration" default="120"/>
  <arg name="bag"/>
  <arg name="report" default=""/>
  <arg name="realtime" default="true"/>
  <arg name="gyro_turn_on_bias" default="0.2" doc="[deg/s] sigma"/>
  <arg name="gyro_bias_random_walk" default="0.00229" doc="[deg/s^2/sqrt(Hz)]"/>
  <arg name="accel_turn_on_bias" default="0.05" doc="[m/s^2] sigma"/>
  <arg name="accel_bias_random_walk" default="0.001" doc="[m/s^3/sqrt(Hz)]"/>
  <include file="$(find monoquad)/launch/sim_estimation.launch">
    <arg name="trajectory" value="$(arg trajectory)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="duration" value="$(arg duration)"/>
    <arg name="report" value="$(arg report)"/>
    <arg name="realtime" value="$(arg realtime)"/>
    <arg name="vo" value="emulated"/>  <!-- as test/data/attitude_figure8.bag was recorded -->
  </include>
  <!-- Later values override the ones sim_estimation loads. -->
  <param name="/quad_sim/startup/expect_nodes"
         value="attitude_filter position_fuser estimation_monitor robot_state_publisher attitude_recorder"/>
  <param name="/quad_sim/imu/gyro/turn_on_bias" value="$(arg gyro_turn_on_bias)"/>
  <param name="/quad_sim/imu/gyro/bias_random_walk" value="$(arg gyro_bias_random_walk)"/>
  <param name="/quad_sim/imu/accel/turn_on_bias" value="$(arg accel_turn_on_bias)"/>
  <param name="/quad_sim/imu/accel/bias_random_walk" value="$(arg accel_bias_random_walk)"/>
  <!-- Higher priority (root only; otherwise nice warns and runs it as is): the machine may be
       shared with other simulations. -->
  <node pkg="rosbag" type="record" name="attitude_recorder" launch-prefix="nice -n -15"
        args="-O $(arg bag) -b 0 /imu/data_raw /vo/pose /vo/status /ground_truth/odom"/>
</launch>
