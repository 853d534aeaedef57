# SPDX-License-Identifier: MIT
# The SIL simulator `earshot-sim` (subcommands detect, run, merge, bearing). Everything but main.cpp
# goes into the earshot_sim library so the SIL tests can drive it directly.
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

file(GLOB_RECURSE EARSHOT_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(earshot_sim STATIC ${EARSHOT_SIM_SOURCES})
target_include_directories(earshot_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(earshot_sim PUBLIC earshot_core CLI11::CLI11 tomlplusplus::tomlplusplus
                      nlohmann_json::nlohmann_json
                      PRIVATE earshot_warnings)
foreach(lib earshot_app earshot_hal_host earshot_hal_host_audio earshot_hal_host_alsa earshot_hal_host_mujoco)
  if(TARGET ${lib})
    target_link_libraries(earshot_sim PUBLIC ${lib})
  endif()
endforeach()

add_executable(earshot-sim main.cpp)
target_link_libraries(earshot-sim PRIVATE earshot_sim earshot_warnings)
