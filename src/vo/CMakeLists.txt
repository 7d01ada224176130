# The tests render textured frames with the simulator's camera (the realistic case).
monoquad_module(vo LIBS monoquad_common ${OpenCV_LIBRARIES} TEST_LIBS monoquad_sim NODES vo=src/nodes/vo.cpp)
