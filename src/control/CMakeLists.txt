# The control tests fly the simulator's motor model and drag parameters (test/control/closed_loop.h).
monoquad_module(control LIBS monoquad_common TEST_LIBS monoquad_sim
  NODES controller=src/nodes/controller.cpp mission=src/nodes/mission.cpp)
