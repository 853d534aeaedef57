# SPDX-License-Identifier: MIT
# hal/host: the simulated plant, the imperfect odometry, the host audio input, the ALSA capture
# and the MuJoCo plant.
earshot_add_doctest(NAME hal_host SOURCES host/test_simulated_plant.cpp host/test_imperfect_odometry.cpp
                    LIBS earshot_hal_host)
if(TARGET earshot_hal_host_audio)
  earshot_add_doctest(NAME audio_input SOURCES host/audio/test_audio_input.cpp LIBS earshot_hal_host_audio)
endif()
if(TARGET earshot_hal_host_mujoco)
  earshot_add_doctest(NAME hal_host_mujoco SOURCES host/mujoco/test_diff_drive.cpp host/mujoco/test_mujoco_plant.cpp
                      LIBS earshot_hal_host_mujoco)
endif()
# Live capture through ALSA, with no sound card: alsa-lib's file plugin and a test ioplug module
# (a real-time capture device) defined in a configuration the test writes (ALSA_CONFIG_PATH).
if(TARGET earshot_hal_host_alsa)
  add_library(earshot_test_alsa_clock MODULE host/audio/alsa_clock_pcm.cpp)
  target_link_libraries(earshot_test_alsa_clock PRIVATE PkgConfig::ALSA earshot_warnings)
  target_compile_definitions(earshot_test_alsa_clock PRIVATE PIC)  # alsa-lib's marker of a loadable plugin
  earshot_add_doctest(NAME alsa_capture SOURCES host/audio/test_alsa_capture.cpp
                      LIBS earshot_hal_host_alsa PkgConfig::ALSA)
  target_compile_definitions(alsa_capture PRIVATE EARSHOT_ALSA_CLOCK_PLUGIN="$<TARGET_FILE:earshot_test_alsa_clock>")
  add_dependencies(alsa_capture earshot_test_alsa_clock)
endif()
