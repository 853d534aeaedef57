# SPDX-License-Identifier: MIT
# Included by tests/fuzz/CMakeLists.txt: raw PCM from a stream, and its int16 timed source.
if(TARGET earshot_hal_host_audio)
  earshot_add_fuzzer(fuzz_pcm_stream SOURCES fuzz_pcm_stream.cpp LIBS earshot_hal_host_audio)
endif()
