monoquad_module(common LIBS ${urdfdom_LIBRARIES} yaml-cpp)
