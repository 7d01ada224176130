# The simulator: core library from sim/src (no ROS), nodes from sim/nodes.
file(GLOB sim_node_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/sim/nodes/*.cpp)
set(sim_nodes "")
foreach(src ${sim_node_sources})
  get_filename_component(name ${src} NAME_WE)
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${src})
  list(APPEND sim_nodes "${name}=${rel}")
endforeach()
# Bullet in double precision (Debian ships both builds): one precision everywhere, and the
# physics keeps sub-millimetre accuracy over long runs. Only sim/src includes Bullet headers.
set(BULLET_FLOAT64_LIBRARIES BulletDynamics-float64 BulletCollision-float64 LinearMath-float64)
monoquad_module(sim SOURCE_DIR sim/src
  LIBS monoquad_common monoquad_power ${BULLET_FLOAT64_LIBRARIES} opencv_core opencv_imgproc opencv_imgcodecs
  INCLUDES ${BULLET_INCLUDE_DIRS}
  NODES ${sim_nodes})
target_compile_definitions(monoquad_sim PRIVATE BT_USE_DOUBLE_PRECISION)
