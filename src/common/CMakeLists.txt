add_library(monoquad_common
  rotation.cpp
  params.cpp
  input_guard.cpp
  airframe.cpp)
target_link_libraries(monoquad_common ${urdfdom_LIBRARIES} yaml-cpp)

monoquad_add_gtest(test_common
  SOURCES ${PROJECT_SOURCE_DIR}/test/common/test_rotation.cpp
          ${PROJECT_SOURCE_DIR}/test/common/test_time_buffer.cpp
          ${PROJECT_SOURCE_DIR}/test/common/test_params.cpp
          ${PROJECT_SOURCE_DIR}/test/common/test_airframe.cpp
  LIBS monoquad_common)
