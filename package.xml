<?xml version="1.0"?>
<package format="2">
  <name>monoquad</name>
  <version>0.1.0</version>
  <description>
    Onboard navigation stack for a 250 mm quadrotor with one downward monocular camera and an
    IMU: semi-direct monocular VO, Madgwick-style attitude filter with a vision heading field,
    13-state position Kalman filter with visual scale, SE(3) cascaded controller with hand launch,
    active-SLAM planner, and a Bullet quadrotor simulator with a synthetic downward camera.
  </description>
  <maintainer email="dev@monoquad.invalid">monoquad developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>rosbag</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>cv_bridge</depend>
  <depend>image_transport</depend>
  <depend>urdf</depend>
  <depend>eigen</depend>
  <depend>libopencv-dev</depend>
  <depend>libceres-dev</depend>
  <depend>bullet</depend>
  <depend>liburdfdom-dev</depend>
  <depend>yaml-cpp</depend>

  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
