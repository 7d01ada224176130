monoquad_module(control LIBS monoquad_common
  NODES controller=src/nodes/controller.cpp mission=src/nodes/mission.cpp)
