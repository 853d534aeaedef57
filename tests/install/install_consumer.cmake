# SPDX-License-Identifier: MIT
# ctest script (tests/install/CMakeLists.txt): the installed package, used by examples/consumer.
#   MODE=host: install BUILD_DIR into WORK_DIR/host; configure, build and run the consumer
#              against it with CMake, then build and run it again with pkg-config's flags.
#   MODE=mcu:  configure the repository for MCU with tools/cmake/arm-none-eabi.cmake (as the
#              mcu-* presets do), build only earshot_core and earshot_app, install them into
#              WORK_DIR/<mcu>; cross-build the consumer against that prefix, check the ELF with
#              tools/fw/symbol_gate.py (no heap, exceptions, abort) and run it under QEMU.
# Any step that fails (configure, build, link, symbols, a non-zero exit) fails the test.
foreach(var SOURCE_DIR BUILD_DIR WORK_DIR GENERATOR CTEST PYTHON MODE)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "install_consumer.cmake: ${var} is not set")
  endif()
endforeach()
set(consumer_src ${SOURCE_DIR}/examples/consumer)
set(toolchain ${SOURCE_DIR}/tools/cmake/arm-none-eabi.cmake)

# Runs a command; on failure stops the test with its output. The output is left in `step_output`.
function(step name)
  string(TIMESTAMP t0 "%s")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  string(TIMESTAMP t1 "%s")
  math(EXPR secs "${t1} - ${t0}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "FAILED: ${name} (exit ${rc})\n${out}")
  endif()
  message(STATUS "${name}: ok (${secs} s)")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

# The consumer ran, passed, and said so.
function(expect_ok name output)
  string(REGEX MATCH "earshot consumer ok[^\n]*" line "${output}")
  if(NOT line)
    message(FATAL_ERROR "FAILED: ${name}: no 'earshot consumer ok' line in\n${output}")
  endif()
  message(STATUS "${name}: ${line}")
endfunction()

# The consumer's configure found the package under `prefix`, not some other installed one.
function(expect_package_from build_dir prefix)
  file(STRINGS ${build_dir}/CMakeCache.txt dir REGEX "^earshot_DIR:")
  string(REGEX REPLACE "^earshot_DIR:[A-Z]*=" "" dir "${dir}")
  if(NOT dir STREQUAL "${prefix}/lib/cmake/earshot")
    message(FATAL_ERROR "FAILED: the consumer in ${build_dir} found earshot at '${dir}', not under ${prefix}")
  endif()
endfunction()

if(MODE STREQUAL "host")
  set(prefix ${WORK_DIR}/host)
  set(consumer ${WORK_DIR}/consumer-host)
  file(REMOVE_RECURSE ${prefix} ${consumer})
  step("install the host build" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
  step("configure the consumer" ${CMAKE_COMMAND} -S ${consumer_src} -B ${consumer} -G "${GENERATOR}"
       -DCMAKE_C_COMPILER=${HOST_C} -DCMAKE_CXX_COMPILER=${HOST_CXX} -DCMAKE_PREFIX_PATH=${prefix})
  expect_package_from(${consumer} ${prefix})
  step("build the consumer" ${CMAKE_COMMAND} --build ${consumer} -j2)
  step("run the consumer" ${CTEST} --test-dir ${consumer} -V)
  expect_ok("host consumer (CMake)" "${step_output}")

  # The same program built from earshot.pc alone.
  set(ENV{PKG_CONFIG_PATH} ${prefix}/lib/pkgconfig)
  step("pkg-config earshot" ${PKG_CONFIG} --cflags --libs earshot)
  string(STRIP "${step_output}" pc_flags)
  foreach(flag -ffp-contract=off -fno-math-errno -DEIGEN_NO_MALLOC "-I${prefix}/include" -learshot_core)
    if(NOT " ${pc_flags} " MATCHES " ${flag} ")
      message(FATAL_ERROR "FAILED: pkg-config earshot gives '${pc_flags}': no ${flag}")
    endif()
  endforeach()
  separate_arguments(pc_flags UNIX_COMMAND "${pc_flags}")
  step("build the consumer with pkg-config" ${HOST_CXX} -std=c++20 -O2 ${consumer_src}/main.cpp
       ${consumer_src}/report_host.cpp ${pc_flags} -o ${consumer}/earshot_consumer_pc)
  step("run the pkg-config consumer" ${consumer}/earshot_consumer_pc)
  expect_ok("host consumer (pkg-config)" "${step_output}")
elseif(MODE STREQUAL "mcu")
  if(NOT DEFINED MCU)
    message(FATAL_ERROR "install_consumer.cmake: MODE=mcu needs MCU")
  endif()
  string(REPLACE "cortex-" "mcu-" tag ${MCU})
  set(libs ${WORK_DIR}/${tag}-build)  # kept between runs: an incremental rebuild
  set(prefix ${WORK_DIR}/${tag})
  set(consumer ${WORK_DIR}/consumer-${tag})
  file(REMOVE_RECURSE ${prefix} ${consumer})
  step("configure the ${MCU} libraries" ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${libs} -G "${GENERATOR}"
       --toolchain ${toolchain} -DEARSHOT_MCU=${MCU} -DCMAKE_BUILD_TYPE=MinSizeRel)
  step("build earshot_core and earshot_app for ${MCU}" ${CMAKE_COMMAND} --build ${libs} -j2
       --target earshot_core earshot_app)
  step("install them" ${CMAKE_COMMAND} --install ${libs} --prefix ${prefix})
  step("configure the firmware consumer" ${CMAKE_COMMAND} -S ${consumer_src} -B ${consumer} -G "${GENERATOR}"
       --toolchain ${toolchain} -DEARSHOT_MCU=${MCU} -DCMAKE_PREFIX_PATH=${prefix})
  expect_package_from(${consumer} ${prefix})
  step("link the firmware consumer" ${CMAKE_COMMAND} --build ${consumer} -j2)
  step("symbol gate (no heap, exceptions or abort)" ${PYTHON} ${SOURCE_DIR}/tools/fw/symbol_gate.py
       --nm arm-none-eabi-nm ${consumer}/earshot_consumer.elf)
  step("run the firmware under QEMU" ${CTEST} --test-dir ${consumer} -V)
  expect_ok("${MCU} consumer" "${step_output}")
else()
  message(FATAL_ERROR "install_consumer.cmake: MODE must be host or mcu, not '${MODE}'")
endif()
