# The fuser's tests and benchmark are fed by the simulator's own IMU, trajectory and VO models
# (test/support/fusion_sim_data.h).
monoquad_module(fusion LIBS monoquad_common TEST_LIBS monoquad_sim NODES position_fuser=src/nodes/position_fuser.cpp)
