# SPDX-License-Identifier: MIT
# Host audio input: files through libsndfile, raw PCM from a stream, frames aligned to sim time.
add_library(earshot_hal_host_audio STATIC src/audio_input.cpp src/timed_audio_source.cpp)
target_include_directories(earshot_hal_host_audio PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(earshot_hal_host_audio PUBLIC earshot_hal_api earshot_core PkgConfig::SNDFILE
                      PRIVATE $<BUILD_INTERFACE:earshot_warnings>)
