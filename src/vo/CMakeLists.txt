monoquad_module(vo LIBS monoquad_common ${OpenCV_LIBRARIES})
# The tests render textured frames with the simulator's camera (the realistic case).
if(TARGET test_vo AND TARGET monoquad_sim)
  target_link_libraries(test_vo monoquad_sim)
endif()
if(TARGET bench_vo_odometry AND TARGET monoquad_sim)
  target_link_libraries(bench_vo_odometry monoquad_sim)
endif()
