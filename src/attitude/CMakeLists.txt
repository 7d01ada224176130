monoquad_module(attitude LIBS monoquad_common NODES attitude_filter=src/nodes/attitude_filter.cpp)
# The tests and benchmarks draw their motion, IMU and VO from the simulator's models
# (test/support/sim_sensors.h); the attitude library itself does not depend on the simulator.
# Built without the sim module (a MONOQUAD_MODULES subset) they cannot link, so the benchmarks
# leave the default build and test_attitude says why it fails.
foreach(target test_attitude bench_attitude_replay bench_attitude_step)
  if(TARGET ${target} AND TARGET monoquad_sim)
    target_link_libraries(${target} monoquad_sim)
  elseif(TARGET ${target})
    set_target_properties(${target} PROPERTIES EXCLUDE_FROM_ALL TRUE)
    message(STATUS "monoquad: ${target} needs the sim module (MONOQUAD_MODULES=\"common;sim;attitude\")")
  endif()
endforeach()
