# SPDX-License-Identifier: MIT
# Audio: detector building blocks and detectors (firmware language subset), host audio input,
# the detect command line and a small seeded corpus run through the evaluation.
earshot_add_doctest(NAME audio_core SOURCES test_features.cpp test_detectors.cpp test_ring.cpp test_fail_safe.cpp LIBS earshot_core EMBEDDED)
# Long double-precision reference loops: optimise them even in Debug so ctest stays quick.
set_source_files_properties(test_features.cpp test_detectors.cpp PROPERTIES COMPILE_OPTIONS "-O2")

if(TARGET earshot_hal_host_audio)
  earshot_add_doctest(NAME audio_input SOURCES test_audio_input.cpp LIBS earshot_hal_host_audio)
endif()

if(TARGET earshot-sim)
  find_program(EARSHOT_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(EARSHOT_DEBIAN_PYTHON)
    add_test(NAME audio_detect_cli
             COMMAND ${EARSHOT_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_detect_cli.py
                     --sim $<TARGET_FILE:earshot-sim> --workdir ${CMAKE_CURRENT_BINARY_DIR}/cli)
    # Regression test of a measured property: the robust detector meets the issue's targets on a
    # small seeded corpus (generated here, never committed).
    add_test(NAME audio_eval_small
             COMMAND ${EARSHOT_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/tools/audio/evaluate.py
                     --sim $<TARGET_FILE:earshot-sim> --workdir ${CMAKE_CURRENT_BINARY_DIR}/eval --sets small --check --regenerate)
    set_tests_properties(audio_eval_small PROPERTIES TIMEOUT 120 LABELS audio)
  endif()
endif()
