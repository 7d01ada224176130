# The simulator: core library from sim/src (no ROS), nodes from sim/nodes.
file(GLOB sim_node_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/sim/nodes/*.cpp)
set(sim_nodes "")
foreach(src ${sim_node_sources})
  get_filename_component(name ${src} NAME_WE)
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${src})
  list(APPEND sim_nodes "${name}=${rel}")
endforeach()
monoquad_module(sim SOURCE_DIR sim/src
  LIBS monoquad_common ${BULLET_LIBRARIES} ${OpenCV_LIBRARIES}
  NODES ${sim_nodes})
