# SPDX-License-Identifier: MIT
# Included by tests/fuzz/CMakeLists.txt: the jackhammer detectors on arbitrary samples.
earshot_add_fuzzer(fuzz_detectors SOURCES fuzz_detectors.cpp LIBS earshot_core)
