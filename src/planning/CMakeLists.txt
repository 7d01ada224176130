monoquad_module(planning LIBS monoquad_common NODES active_planner=src/nodes/active_planner.cpp)
