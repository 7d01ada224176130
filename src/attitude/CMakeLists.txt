monoquad_module(attitude LIBS monoquad_common NODES attitude_filter=src/nodes/attitude_filter.cpp)
