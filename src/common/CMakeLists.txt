monoquad_module(common LIBS ${urdfdom_LIBRARIES} yaml-cpp INCLUDES ${urdfdom_INCLUDE_DIRS})
