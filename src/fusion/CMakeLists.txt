monoquad_module(fusion LIBS monoquad_common NODES position_fuser=src/nodes/position_fuser.cpp)
# The fuser's tests and benchmark are fed by the simulator's own IMU, trajectory and VO models
# (test/support/fusion_sim_data.h).
if(TARGET test_fusion AND TARGET monoquad_sim)
  target_link_libraries(test_fusion monoquad_sim)
endif()
if(TARGET bench_fusion_predict_update AND TARGET monoquad_sim)
  target_link_libraries(bench_fusion_predict_update monoquad_sim)
endif()
