# The tests and benchmarks draw their motion, IMU and VO from the simulator's models
# (test/support/sim_sensors.h); the attitude library itself does not depend on the simulator.
monoquad_module(attitude LIBS monoquad_common TEST_LIBS monoquad_sim NODES attitude_filter=src/nodes/attitude_filter.cpp
                                 accel_calibration=src/nodes/accel_calibration.cpp)
