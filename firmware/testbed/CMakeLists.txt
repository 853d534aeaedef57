# SPDX-License-Identifier: MIT
# The portable test bed: the on-target plant, the trial clock, the line formatter, the benchmark
# obstacle fields and the processor-in-the-loop trial runner. Neither board code nor the product
# loop: it builds unchanged for the host and for Cortex-M, under the firmware rules (no heap, no
# exceptions, no printf, float). The board mains, the host PIL reference and tools/bench/loop
# link it; it may include the core, the app and the port interfaces, never a port implementation.
add_library(earshot_testbed STATIC src/unicycle_plant.cpp)
target_include_directories(earshot_testbed PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(earshot_testbed PUBLIC earshot_core earshot_hal_api PRIVATE earshot_warnings earshot_embedded)

# earshot_add_trial_library(NAME <target> GEN_DIR <dir> [DEPENDS <target>...]): the PIL trial
# runner over the trial that tools/fw/gen_trial.py generated into <dir> (trial_data.hpp, the
# clip's trial_clip.S and trial_clip.raw), as an OBJECT library in the calling directory.
function(earshot_add_trial_library)
  cmake_parse_arguments(TL "" "NAME;GEN_DIR" "DEPENDS" ${ARGN})
  set(trial_cpp ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/src/pil_trial.cpp)
  set_source_files_properties(${TL_GEN_DIR}/trial_clip.S PROPERTIES GENERATED TRUE
                              COMPILE_OPTIONS "-Wa,-I${TL_GEN_DIR}" OBJECT_DEPENDS ${TL_GEN_DIR}/trial_clip.raw)
  set_source_files_properties(${trial_cpp} PROPERTIES OBJECT_DEPENDS ${TL_GEN_DIR}/trial_data.hpp)
  add_library(${TL_NAME} OBJECT ${trial_cpp} ${TL_GEN_DIR}/trial_clip.S)
  target_include_directories(${TL_NAME} PUBLIC ${TL_GEN_DIR})
  target_link_libraries(${TL_NAME} PUBLIC earshot_testbed earshot_app earshot_hal_api earshot_core
                        PRIVATE earshot_warnings earshot_embedded)
  if(TL_DEPENDS)
    add_dependencies(${TL_NAME} ${TL_DEPENDS})
  endif()
endfunction()
