# SPDX-License-Identifier: MIT
# Host audio input: files through libsndfile, raw PCM from a stream, frames aligned to sim time.
add_library(earshot_hal_host_audio STATIC src/audio_input.cpp src/timed_audio_source.cpp)
target_include_directories(earshot_hal_host_audio PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(earshot_hal_host_audio PUBLIC earshot_hal_api earshot_core PkgConfig::SNDFILE
                      PRIVATE $<BUILD_INTERFACE:earshot_warnings>)

# Live microphone input through ALSA (libasound2-dev), where alsa-lib is found: a library of its
# own, so the file input and the installed package do not depend on it. Its users see
# EARSHOT_HAVE_ALSA=1; without alsa-lib the target does not exist.
pkg_check_modules(ALSA IMPORTED_TARGET GLOBAL alsa)  # GLOBAL: the tests use alsa-lib directly too
if(ALSA_FOUND)
  add_library(earshot_hal_host_alsa STATIC src/alsa_capture.cpp)
  target_include_directories(earshot_hal_host_alsa PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(earshot_hal_host_alsa PUBLIC earshot_hal_api PRIVATE PkgConfig::ALSA earshot_warnings)
  target_compile_definitions(earshot_hal_host_alsa PUBLIC EARSHOT_HAVE_ALSA=1)
endif()
