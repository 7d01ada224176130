# monoquad_ros: the ROS glue every node shares (include/monoquad/ros/: parameter source, start-up
# skeleton, message conversions). Node executables are defined by their module's CMakeLists
# (monoquad_module NODES) from sources in src/nodes/ and sim/nodes/.
add_library(monoquad_ros lockstep.cpp node_diagnostics.cpp ros_params.cpp vo_publisher.cpp vo_reset.cpp)
target_include_directories(monoquad_ros PUBLIC ${MONOQUAD_CORE_INCLUDE_DIRS})
target_include_directories(monoquad_ros SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR} ${MONOQUAD_ROS_INCLUDE_DIRS})
target_link_libraries(monoquad_ros monoquad_common ${catkin_LIBRARIES})
add_dependencies(monoquad_ros ${PROJECT_NAME}_generate_messages_cpp)
