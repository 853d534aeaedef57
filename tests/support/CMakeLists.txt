# SPDX-License-Identifier: MIT
# Shared test support, compiled into each test executable with that executable's own flags
# (so the doctest implementation and the tests agree on DOCTEST_CONFIG_NO_EXCEPTIONS):
# the doctest main and the allocation counter that replaces global new/delete and malloc/free.
# The folder also holds the header-only oracles the tests share (the brute-force QP, the RK4
# unicycle, the ellipse h1, the audio feature references) and the include-rule fixture tree.
add_library(earshot_test_support INTERFACE)
target_sources(earshot_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/doctest_main.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/alloc_counter.cpp)
target_include_directories(earshot_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(earshot_test_support INTERFACE doctest::doctest)
