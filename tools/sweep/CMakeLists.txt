# SPDX-License-Identifier: MIT
# earshot-sweep: random obstacle fields (and, `earshot-sweep sites`, random sites over what users
# set) through sim::runTrial (the firmware ControlLoop on the simulated plant). Added by tests/sim
# (it needs earshot_sim).
add_library(earshot_sweep STATIC sweep.cpp sites.cpp)
target_include_directories(earshot_sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(earshot_sweep PUBLIC earshot_sim PRIVATE earshot_warnings)
find_package(Threads REQUIRED)
target_link_libraries(earshot_sweep PUBLIC Threads::Threads)
add_executable(earshot-sweep main.cpp)
target_link_libraries(earshot-sweep PRIVATE earshot_sweep earshot_warnings)
