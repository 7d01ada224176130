monoquad_module(fusion LIBS monoquad_common NODES position_fuser=src/nodes/position_fuser.cpp)
