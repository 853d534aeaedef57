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
  if(TARGET earshot_test_alsa_clock)  # a test ALSA device (tests/hal), for the live-microphone case
    target_link_libraries(dds_node PRIVATE earshot_hal_host_alsa)
    target_compile_definitions(dds_node PRIVATE EARSHOT_ALSA_CLOCK_PLUGIN="$<TARGET_FILE:earshot_test_alsa_clock>")
    add_dependencies(dds_node earshot_test_alsa_clock)
  endif()
  earshot_add_doctest(NAME dds_node_config SOURCES test_node_config.cpp test_held_odometry.cpp LIBS earshot_node)
  target_compile_definitions(dds_node_config PRIVATE EARSHOT_DDS_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
endif()

# The executable: bad configs fail with one line naming the file and the key, a good one runs.
if(TARGET earshot-node)
  set(_node $<TARGET_FILE:earshot-node>)
  set(_data ${CMAKE_CURRENT_SOURCE_DIR}/data)
  function(earshot_node_cli_error name regex)
    add_test(NAME dds_node_cli:${name} COMMAND ${CMAKE_COMMAND} -DREGEX=${regex} -P
                                               ${PROJECT_SOURCE_DIR}/tests/sim/expect_error.cmake -- ${ARGN})
  endfunction()
  earshot_node_cli_error(unknown_key "bad-key.toml:4: unknown key 'topics.odm'" ${_node} --config ${_data}/bad-key.toml)
  earshot_node_cli_error(bad_qos "bad-qos.toml:4: qos.cmd_vel.reliability must be \"reliable\" or \"best_effort\", not \"sometimes\""
                         ${_node} --config ${_data}/bad-qos.toml)
  if(TARGET earshot_hal_host_alsa)
    earshot_node_cli_error(missing_device "missing-device.toml: audio.device: ALSA device 'hw:97': "
                           ${_node} --config ${_data}/missing-device.toml)
  else()
    earshot_node_cli_error(no_alsa "missing-device.toml: audio.source: \"alsa\" but this build has no ALSA"
                           ${_node} --config ${_data}/missing-device.toml)
  endif()
  earshot_node_cli_error(missing_config "^/nonexistent.toml: cannot open the node's config file"
                         ${_node} --config /nonexistent.toml)
  earshot_node_cli_error(bad_flag "^earshot-node: .*--bogus" ${_node} --config ${_data}/bad-key.toml --bogus)
  # The shipped example starts (loopback-only DDS, a domain of its own) and stops cleanly.
  add_test(NAME dds_node_cli:example_runs COMMAND ${_node} --config ${PROJECT_SOURCE_DIR}/examples/node.toml
                                                  --domain-id 231 --duration 1)
  set_tests_properties(dds_node_cli:example_runs PROPERTIES
    ENVIRONMENT "CYCLONEDDS_URI=<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces><AllowMulticast>false</AllowMulticast></General></Domain></CycloneDDS>"
    PASS_REGULAR_EXPRESSION "running circular-plus at 50 Hz.*started in 0\\.[0-9]+ s.*[0-9]+ ticks")
endif()
