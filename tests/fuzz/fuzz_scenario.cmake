# SPDX-License-Identifier: MIT
# Included by tests/fuzz/CMakeLists.txt: the TOML scenario parser.
if(TARGET earshot_sim)
  earshot_add_fuzzer(fuzz_scenario SOURCES fuzz_scenario.cpp LIBS earshot_sim)
endif()
