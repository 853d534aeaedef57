# SPDX-License-Identifier: MIT
# hal/host: the simulated plant and the host audio input.
earshot_add_doctest(NAME hal_host SOURCES host/test_simulated_plant.cpp LIBS earshot_hal_host)
if(TARGET earshot_hal_host_audio)
  earshot_add_doctest(NAME audio_input SOURCES host/audio/test_audio_input.cpp LIBS earshot_hal_host_audio)
endif()
