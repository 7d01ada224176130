cmake_minimum_required(VERSION 3.16)
project(monoquad)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# No fused multiply-add contraction: GCC fuses a * b + c by default wherever the target has FMA
# (arm64 always, x86-64 with -march=native), which rounds differently from x86-64's baseline, so
# the same seed would fly, render and test differently on the Odroid-class board.
add_compile_options(-ffp-contract=off)

# Sanitizers for every target (scripts/sanitize.sh): a comma list for -fsanitize=, e.g.
# "address,undefined" or "thread"; empty: none.
set(MONOQUAD_SANITIZE "" CACHE STRING "sanitizers (-fsanitize= list) for every target; empty: none")
if(MONOQUAD_SANITIZE)
  add_compile_options(-fsanitize=${MONOQUAD_SANITIZE} -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${MONOQUAD_SANITIZE})
endif()

# Modules to build (default: all that exist). A developer may build a subset:
#   -DMONOQUAD_MODULES="common;attitude"
set(MONOQUAD_ALL_MODULES common power sim attitude fusion control vo planning flow)
set(MONOQUAD_MODULES "all" CACHE STRING "monoquad modules to build (all, or a list)")
if(MONOQUAD_MODULES STREQUAL "all")
  set(MONOQUAD_MODULES ${MONOQUAD_ALL_MODULES})
endif()

# MONOQUAD_CORE_ONLY: the core libraries and their gtests alone, without catkin or ROS (no
# messages, nodes, rostests or install rules), as the arm64 cross-build needs them
# (scripts/cross_arm64.sh); the modules' CMakeLists are the same in both builds.
option(MONOQUAD_CORE_ONLY "build only the core libraries and their gtests, without catkin/ROS" OFF)

if(MONOQUAD_CORE_ONLY)
  enable_testing()
  find_package(GTest REQUIRED)
else()
  # What the nodes use (a module that needs more adds it here, where its nodes use it; package.xml
  # already lists what the VO and the planner will need: cv_bridge, image_transport, Ceres).
  find_package(catkin REQUIRED COMPONENTS
    roscpp roslib rostest std_msgs std_srvs sensor_msgs nav_msgs geometry_msgs visualization_msgs
    rosgraph_msgs diagnostic_updater dynamic_reconfigure tf2_ros message_generation nodelet pluginlib)
endif()
find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d video calib3d)
find_package(Bullet REQUIRED)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)

if(NOT MONOQUAD_CORE_ONLY)
  catkin_python_setup()  # python/monoquad_eval (setup.py)

  file(GLOB MONOQUAD_MSG_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/msg ${CMAKE_CURRENT_SOURCE_DIR}/msg/*.msg)
  add_message_files(FILES ${MONOQUAD_MSG_FILES})
  file(GLOB MONOQUAD_SRV_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/srv ${CMAKE_CURRENT_SOURCE_DIR}/srv/*.srv)
  add_service_files(FILES ${MONOQUAD_SRV_FILES})
  generate_messages(DEPENDENCIES std_msgs geometry_msgs)

  file(GLOB MONOQUAD_CFG_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/cfg/*.cfg)
  if(MONOQUAD_CFG_FILES)
    generate_dynamic_reconfigure_options(${MONOQUAD_CFG_FILES})
  endif()

  catkin_package(
    INCLUDE_DIRS include sim/include
    CATKIN_DEPENDS message_runtime roscpp std_msgs sensor_msgs nav_msgs geometry_msgs
    DEPENDS EIGEN3)
endif()

# Include directories are per target: a core library sees the project's core headers, Eigen
# and what it links (OpenCV's and yaml-cpp's targets carry their own); only monoquad_ros and the
# nodes see ROS and the generated messages. Debian puts ROS's headers in /usr/include, where no
# include path can hide them, so scripts/check_layering.py runs before any core library
# compiles and fails the build when core code includes a ROS header.
set(MONOQUAD_CORE_INCLUDE_DIRS ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/sim/include)
set(MONOQUAD_ROS_INCLUDE_DIRS ${CATKIN_DEVEL_PREFIX}/include ${catkin_INCLUDE_DIRS})
add_custom_target(monoquad_layering ALL
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_layering.py ${PROJECT_SOURCE_DIR}
  COMMENT "monoquad: checking that core code includes no ROS header")

# monoquad_add_gtest(<target> SOURCES <files...> LIBS <libs...>): a gtest binary run by
# run_tests (ctest with MONOQUAD_CORE_ONLY), with gtest's main() and MONOQUAD_SOURCE_DIR defined
# for test data paths.
function(monoquad_add_gtest target)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  if(CATKIN_ENABLE_TESTING)
    catkin_add_gtest(${target} ${ARG_SOURCES})
    target_link_libraries(${target} gtest_main)
  elseif(MONOQUAD_CORE_ONLY)
    add_executable(${target} ${ARG_SOURCES})
    target_link_libraries(${target} GTest::gtest_main)
    add_test(NAME ${target} COMMAND ${target})  # through CMAKE_CROSSCOMPILING_EMULATOR if set
  else()
    return()
  endif()
  target_compile_definitions(${target} PRIVATE MONOQUAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${target} ${ARG_LIBS})
endfunction()

# monoquad_module(<module> [SOURCE_DIR dir] [LIBS libs...] [INCLUDES dirs...] [TEST_LIBS libs...]
#                 [NODES name=source.cpp ...])
# The one pattern every module follows:
#   - core library monoquad_<module> from <SOURCE_DIR>/*.cpp (default src/<module>), no ROS,
#     linked with LIBS only; INCLUDES: header folders of libraries that carry none (Bullet);
#   - one node executable per NODES entry "name=path" (path relative to the package root),
#     linked with the core library and monoquad_ros;
#   - gtest binary test_<module> from test/<module>/test_*.cpp, rostests test/<module>/*.test;
#   - benchmark executables bench_<file> from test/bench/<module>_*.cpp (run by scripts/bench.sh);
#   - TEST_LIBS: what the tests and benchmarks link beyond the core library (monoquad_sim, whose
#     models feed them); in a MONOQUAD_MODULES subset without it they leave the default build.
function(monoquad_module module)
  cmake_parse_arguments(ARG "" "SOURCE_DIR" "LIBS;INCLUDES;TEST_LIBS;NODES" ${ARGN})
  if(MONOQUAD_CORE_ONLY)
    set(ARG_NODES "")  # nodes need ROS
  endif()
  if(NOT ARG_SOURCE_DIR)
    set(ARG_SOURCE_DIR src/${module})
  endif()
  set(lib monoquad_${module})
  set(test_targets "")
  file(GLOB core_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${ARG_SOURCE_DIR}/*.cpp)
  add_library(${lib} ${core_sources})
  target_include_directories(${lib} PUBLIC ${MONOQUAD_CORE_INCLUDE_DIRS})
  target_include_directories(${lib} SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR} ${ARG_INCLUDES})
  target_link_libraries(${lib} ${ARG_LIBS})
  add_dependencies(${lib} monoquad_layering)
  foreach(node ${ARG_NODES})
    string(REPLACE "=" ";" parts ${node})
    list(GET parts 0 node_name)
    list(GET parts 1 node_source)
    add_executable(${node_name} ${PROJECT_SOURCE_DIR}/${node_source})
    target_include_directories(${node_name} SYSTEM PRIVATE ${MONOQUAD_ROS_INCLUDE_DIRS})
    target_link_libraries(${node_name} ${lib} monoquad_ros ${catkin_LIBRARIES})
    add_dependencies(${node_name} ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
    if(TARGET ${PROJECT_NAME}_gencfg)
      add_dependencies(${node_name} ${PROJECT_NAME}_gencfg)
    endif()
  endforeach()
  file(GLOB test_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/${module}/test_*.cpp)
  if(test_sources)
    monoquad_add_gtest(test_${module} SOURCES ${test_sources} LIBS ${lib})
  endif()
  if(CATKIN_ENABLE_TESTING)
    file(GLOB rostests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/${module}/*.test)
    foreach(t ${rostests})
      add_rostest(${t})  # absolute: rostest names the results after the path in the package
    endforeach()
  endif()
  file(GLOB benches CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/bench/${module}_*.cpp)
  foreach(b ${benches})
    get_filename_component(bname ${b} NAME_WE)
    add_executable(bench_${bname} ${b})
    target_link_libraries(bench_${bname} ${lib})
    list(APPEND test_targets bench_${bname})
  endforeach()
  if(TARGET test_${module})
    list(APPEND test_targets test_${module})
  endif()
  set(missing "")
  foreach(l ${ARG_TEST_LIBS})
    if(NOT TARGET ${l})
      list(APPEND missing ${l})
    endif()
  endforeach()
  foreach(t ${test_targets})
    if(missing)
      set_target_properties(${t} PROPERTIES EXCLUDE_FROM_ALL TRUE)
      message(STATUS "monoquad: ${t} needs ${missing} (add its module to MONOQUAD_MODULES)")
    else()
      target_link_libraries(${t} ${ARG_TEST_LIBS})
    endif()
  endforeach()
endfunction()

# ROS-side helpers shared by every node (library monoquad_ros, headers include/monoquad/ros/).
if(NOT MONOQUAD_CORE_ONLY)
  add_subdirectory(src/ros)
endif()

# One folder per module; each defines its core library monoquad_<module>, its nodes
# (sources in src/nodes/) and its tests (sources in test/<module>/).
foreach(module ${MONOQUAD_MODULES})
  if(module STREQUAL "sim")
    set(module_dir sim)
  else()
    set(module_dir src/${module})
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module_dir}/CMakeLists.txt)
    add_subdirectory(${module_dir})
  endif()
endforeach()

# Fuzz targets of the core entry points and the replay of their inputs (test/fuzz/CMakeLists.txt).
add_subdirectory(test/fuzz)

# The onboard nodes as nodelets for one manager (nodelet_plugins.xml, docs/architecture.md
# "Nodelets"): the same sources as their executables, compiled with MONOQUAD_AS_NODELET (the
# nodelet class instead of main()); those whose module is built.
if(NOT MONOQUAD_CORE_ONLY)
  set(nodelet_sources "")
  set(nodelet_libs "")
  foreach(entry attitude=attitude_filter fusion=position_fuser control=controller vo=vo planning=active_planner flow=flow)
    string(REPLACE "=" ";" parts ${entry})
    list(GET parts 0 m)
    list(GET parts 1 n)
    if(m IN_LIST MONOQUAD_MODULES)
      list(APPEND nodelet_sources ${PROJECT_SOURCE_DIR}/src/nodes/${n}.cpp)
      list(APPEND nodelet_libs monoquad_${m})
    endif()
  endforeach()
  if(nodelet_sources)
    add_library(monoquad_nodelets SHARED ${nodelet_sources})
    target_compile_definitions(monoquad_nodelets PRIVATE MONOQUAD_AS_NODELET)
    target_include_directories(monoquad_nodelets SYSTEM PRIVATE ${MONOQUAD_ROS_INCLUDE_DIRS})
    target_link_libraries(monoquad_nodelets ${nodelet_libs} monoquad_ros ${catkin_LIBRARIES})
    add_dependencies(monoquad_nodelets ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg)
  endif()
endif()

# Closed-loop regression suites: they need the simulator and the whole estimator/control chain.
set(integration_modules sim attitude fusion control)
set(have_all_integration_modules TRUE)
foreach(m ${integration_modules})
  if(NOT m IN_LIST MONOQUAD_MODULES)
    set(have_all_integration_modules FALSE)
  endif()
endforeach()
if(CATKIN_ENABLE_TESTING AND have_all_integration_modules)
  file(GLOB integration_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/integration/*.test)
  foreach(t ${integration_tests})
    add_rostest(${t})
  endforeach()
endif()

# The flight report of a recorded bag (docs/user_guide.md): rostests on synthetic bags, no module
# needed; `rosrun monoquad flight_report` finds the wrapper scripts/flight_report in the source
# tree, installed next to the script it runs.
if(CATKIN_ENABLE_TESTING)
  file(GLOB report_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/report/*.test)
  foreach(t ${report_tests})
    add_rostest(${t})
  endforeach()
endif()
if(NOT MONOQUAD_CORE_ONLY)
  install(PROGRAMS scripts/flight_report scripts/flight_report.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
endif()
