# The tests and the benchmark render the floor with the simulator's camera (test/flow/flow_test_scene.h).
monoquad_module(flow LIBS monoquad_common opencv_core opencv_imgproc opencv_video TEST_LIBS monoquad_sim
  NODES flow=src/nodes/flow.cpp)
