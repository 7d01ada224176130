monoquad_module(planning LIBS monoquad_common monoquad_vo NODES active_planner=src/nodes/active_planner.cpp)
