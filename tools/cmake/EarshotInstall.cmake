# SPDX-License-Identifier: MIT
# `cmake --install` rules: the headers, the static libraries and a relocatable CMake package
# (earshotConfig.cmake, earshotConfigVersion.cmake, the exported targets earshot::*), plus a
# pkg-config file. A host build installs host libraries; a cross build (mcu-* presets) installs
# the same core, app and port headers compiled for its CPU, and no host HAL. docs/install.md.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(EARSHOT_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/earshot
    CACHE STRING "Where earshotConfig.cmake is installed (relative to the prefix)")
mark_as_advanced(EARSHOT_INSTALL_CMAKEDIR)

# --- Headers -------------------------------------------------------------------------------
# Core and app headers share include/earshot/ (earshot/app/ is the app's); the port interfaces
# are include/hal/.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/firmware/core/include/ ${PROJECT_SOURCE_DIR}/firmware/app/include/
                  ${PROJECT_SOURCE_DIR}/hal/include/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")

# --- Libraries and their exported targets ------------------------------------------------
set_target_properties(earshot_core PROPERTIES EXPORT_NAME core)
set_target_properties(earshot_app PROPERTIES EXPORT_NAME app)
set_target_properties(earshot_hal_api PROPERTIES EXPORT_NAME hal_api)
install(TARGETS earshot_core earshot_app earshot_hal_api EXPORT earshotTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT earshotTargets NAMESPACE earshot:: DESTINATION ${EARSHOT_INSTALL_CMAKEDIR})

# The host HAL (simulated plant, clocks, CSV telemetry, libsndfile audio): the `hal_host`
# component of the package, in its own export set so that a core-only consumer does not need
# libsndfile.
if(NOT CMAKE_CROSSCOMPILING AND TARGET earshot_hal_host AND TARGET earshot_hal_host_audio)
  set_target_properties(earshot_hal_host PROPERTIES EXPORT_NAME hal_host)
  set_target_properties(earshot_hal_host_audio PROPERTIES EXPORT_NAME hal_host_audio)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/hal/host/include/ ${PROJECT_SOURCE_DIR}/hal/host/audio/include/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h"
          PATTERN "alsa_capture.hpp" EXCLUDE)  # its library (ALSA) is not part of the package
  install(TARGETS earshot_hal_host earshot_hal_host_audio EXPORT earshotHalHostTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT earshotHalHostTargets NAMESPACE earshot:: DESTINATION ${EARSHOT_INSTALL_CMAKEDIR})
endif()

# --- Package configuration and version -----------------------------------------------------
# What the libraries were built for, recorded in the config: empty on the host; on a cross
# build the core (EARSHOT_MCU) and its CPU flags, which a firmware must compile with as well.
set(EARSHOT_PACKAGE_MCU "")
set(EARSHOT_PACKAGE_CPU_FLAGS "")
if(CMAKE_CROSSCOMPILING)
  set(EARSHOT_PACKAGE_MCU "${EARSHOT_MCU}")
  set(EARSHOT_PACKAGE_CPU_FLAGS "${EARSHOT_CPU_FLAGS} -mthumb -mfloat-abi=hard")
endif()

set(_earshot_pkg_dir ${PROJECT_BINARY_DIR}/earshot-package)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/earshotConfig.cmake.in ${_earshot_pkg_dir}/earshotConfig.cmake
                              INSTALL_DESTINATION ${EARSHOT_INSTALL_CMAKEDIR})
# 0.x: a minor release may change the API, so only the same major.minor is compatible. The
# version file also rejects a package built for another pointer size (host vs MCU).
write_basic_package_version_file(${_earshot_pkg_dir}/earshotConfigVersion.cmake VERSION ${PROJECT_VERSION}
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${_earshot_pkg_dir}/earshotConfig.cmake ${_earshot_pkg_dir}/earshotConfigVersion.cmake
        DESTINATION ${EARSHOT_INSTALL_CMAKEDIR})

# --- pkg-config ----------------------------------------------------------------------------
# earshot.pc (core + app) is written at install time, so `prefix=` is the prefix actually
# installed to (`cmake --install --prefix DIR` overrides the configured one).
get_target_property(_earshot_defs earshot_core INTERFACE_COMPILE_DEFINITIONS)
list(TRANSFORM _earshot_defs PREPEND -D)
list(JOIN _earshot_defs " " _earshot_defs)
list(JOIN EARSHOT_FLOAT_FLAGS " " _earshot_float_flags)
set(_earshot_pc_vars
    "set(EARSHOT_PC_VERSION [==[${PROJECT_VERSION}]==])
     set(EARSHOT_PC_LIBDIR [==[${CMAKE_INSTALL_LIBDIR}]==])
     set(EARSHOT_PC_INCLUDEDIR [==[${CMAKE_INSTALL_INCLUDEDIR}]==])
     set(EARSHOT_PC_CFLAGS [==[${_earshot_float_flags} ${_earshot_defs}]==])")
install(CODE "${_earshot_pc_vars}
  foreach(_v LIBDIR INCLUDEDIR)
    if(NOT IS_ABSOLUTE \"\${EARSHOT_PC_\${_v}}\")
      set(EARSHOT_PC_\${_v} \"\\\${prefix}/\${EARSHOT_PC_\${_v}}\")
    endif()
  endforeach()
  get_filename_component(EARSHOT_PC_PREFIX \"\${CMAKE_INSTALL_PREFIX}\" ABSOLUTE)
  configure_file([==[${CMAKE_CURRENT_LIST_DIR}/earshot.pc.in]==] [==[${_earshot_pkg_dir}/earshot.pc]==] @ONLY)")
install(FILES ${_earshot_pkg_dir}/earshot.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
