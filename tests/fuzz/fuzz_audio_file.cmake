# SPDX-License-Identifier: MIT
# Included by tests/fuzz/CMakeLists.txt: the audio-file reader (libsndfile) on arbitrary bytes.
if(TARGET earshot_hal_host_audio)
  earshot_add_fuzzer(fuzz_audio_file SOURCES fuzz_audio_file.cpp LIBS earshot_hal_host_audio)
endif()
