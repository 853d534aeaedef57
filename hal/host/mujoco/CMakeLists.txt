# SPDX-License-Identifier: MIT
# The MuJoCo physics plant (host only), where MuJoCo is found (libmujoco-dev): a library of its
# own, so the rest of the host HAL and the installed package do not depend on it. Its users see
# EARSHOT_HAVE_MUJOCO=1; without MuJoCo the target does not exist.
find_package(mujoco QUIET)
if(mujoco_FOUND AND TARGET mujoco::mujoco)
  # Debian's package config lists /usr/include/libqhull_r/, which the package does not ship and
  # no MuJoCo header includes; CMake rejects an imported target naming a missing directory.
  get_target_property(_earshot_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  set(_earshot_mujoco_existing)
  foreach(dir IN LISTS _earshot_mujoco_includes)
    if(EXISTS ${dir})
      list(APPEND _earshot_mujoco_existing ${dir})
    endif()
  endforeach()
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_earshot_mujoco_existing}")

  add_library(earshot_hal_host_mujoco STATIC src/mujoco_plant.cpp src/mjcf_world.cpp)
  target_include_directories(earshot_hal_host_mujoco PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(earshot_hal_host_mujoco PUBLIC earshot_hal_host
                        PRIVATE mujoco::mujoco $<BUILD_INTERFACE:earshot_warnings>)
  target_compile_definitions(earshot_hal_host_mujoco PUBLIC EARSHOT_HAVE_MUJOCO=1)
endif()
