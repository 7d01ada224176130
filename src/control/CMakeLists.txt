monoquad_module(control LIBS monoquad_common
  NODES controller=src/nodes/controller.cpp mission=src/nodes/mission.cpp)
# The control tests fly the simulator's motor model and drag parameters (test/control/closed_loop.h).
if(TARGET test_control AND TARGET monoquad_sim)
  target_link_libraries(test_control monoquad_sim)
endif()
