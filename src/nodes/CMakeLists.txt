# ROS-side helpers shared by all nodes. Node executables are defined by their module's
# CMakeLists (src/<module>/CMakeLists.txt) from sources in this folder.
add_library(monoquad_ros ros_params.cpp)
target_link_libraries(monoquad_ros monoquad_common ${catkin_LIBRARIES})
add_dependencies(monoquad_ros ${PROJECT_NAME}_generate_messages_cpp)
