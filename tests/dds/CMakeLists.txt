# SPDX-License-Identifier: MIT
# hal/dds: the ROS 2 wire types and their conversions. Only where hal/dds is built (Cyclone DDS
# found). The wire tests open a loopback-only DDS domain (loopback.hpp); they run in parallel.
if(NOT TARGET earshot_dds_convert)
  return()
endif()
earshot_add_doctest(NAME dds_ros_convert SOURCES test_ros_convert.cpp LIBS earshot_dds_convert)
earshot_add_doctest(NAME dds_wire_layout SOURCES test_wire_layout.cpp LIBS earshot_dds_convert)
