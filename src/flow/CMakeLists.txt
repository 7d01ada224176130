# The tests and the benchmark render the floor with the simulator's camera (test/flow/flow_test_scene.h).
# flow_compare: the side-by-side comparison on a recorded bag (docs/flow.md), with the rosbag API.
monoquad_module(flow LIBS monoquad_common opencv_core opencv_imgproc opencv_video TEST_LIBS monoquad_sim
  NODES flow=src/nodes/flow.cpp flow_compare=src/nodes/flow_compare.cpp)
if(TARGET flow_compare)
  find_package(rosbag REQUIRED)
  target_include_directories(flow_compare SYSTEM PRIVATE ${rosbag_INCLUDE_DIRS})
  target_link_libraries(flow_compare ${rosbag_LIBRARIES})
endif()
