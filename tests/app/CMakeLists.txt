# SPDX-License-Identifier: MIT
# firmware/app: the control loop over the fakes of its ports (tests/fakes), its fault handling
# (docs/reliability.md), goal handling, statistics and the in-loop audio risk stage.
earshot_add_doctest(NAME app SOURCES test_control_loop.cpp test_loop_faults.cpp test_external_nominal.cpp
                    test_state_estimator.cpp test_audio_multichannel.cpp
                    LIBS earshot_app earshot_core earshot_test_fakes)
# The board's DMA ring (header only, no board code) is tested on the host with the risk stage.
target_include_directories(app PRIVATE ${PROJECT_SOURCE_DIR}/hal/mps2/include)
# The stages of a tick one by one (odometry monitor, risk sample, filter stage, tick output),
# built with the firmware language subset like the code under test.
earshot_add_doctest(NAME app_stages SOURCES test_odometry_monitor.cpp test_risk_sample.cpp test_filter_stage.cpp
                    test_tick_output.cpp LIBS earshot_app earshot_core EMBEDDED)
# The route stage (planning, following, unreachable handling) with an ideal follower.
earshot_add_doctest(NAME app_route SOURCES test_route_stage.cpp LIBS earshot_app earshot_core EMBEDDED)
