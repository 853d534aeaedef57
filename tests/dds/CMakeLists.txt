# SPDX-License-Identifier: MIT
# hal/dds: the ROS 2 wire types and their conversions. Only where hal/dds is built (Cyclone DDS
# found). The wire tests open a loopback-only DDS domain (loopback.hpp); they run in parallel.
if(NOT TARGET earshot_dds_convert)
  return()
endif()
earshot_add_doctest(NAME dds_ros_convert SOURCES test_ros_convert.cpp LIBS earshot_dds_convert)
earshot_add_doctest(NAME dds_wire_layout SOURCES test_wire_layout.cpp LIBS earshot_dds_convert)

# earshot-node over loopback DDS, driven by this program and by earshot_fake_robot (a planner
# and a robot in another process, killed mid-run by one test).
if(TARGET earshot_node)
  find_package(CLI11 REQUIRED)
  add_executable(earshot_fake_robot fake_robot.cpp)
  target_link_libraries(earshot_fake_robot PRIVATE earshot_dds_convert CLI11::CLI11 earshot_warnings)
  earshot_add_doctest(NAME dds_node SOURCES test_node_loopback.cpp LIBS earshot_node)
  target_compile_definitions(dds_node PRIVATE EARSHOT_DDS_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                              EARSHOT_FAKE_ROBOT="$<TARGET_FILE:earshot_fake_robot>")
  add_dependencies(dds_node earshot_fake_robot)
  earshot_add_doctest(NAME dds_node_config SOURCES test_node_config.cpp LIBS earshot_node)
  target_compile_definitions(dds_node_config PRIVATE EARSHOT_DDS_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
endif()
