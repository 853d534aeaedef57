# SPDX-License-Identifier: MIT
# cmake -DSIM=... -DSCENARIO=... -DPLOT=... -DWORK=... -P plot_smoke.cmake: a traced run, then the
# plot script, which must write every figure as PNG and SVG.
file(REMOVE_RECURSE ${WORK})
execute_process(COMMAND ${SIM} run ${SCENARIO} --trials 2 --detector paper --out ${WORK}/run --trace
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "earshot-sim run failed: ${err}")
endif()
execute_process(COMMAND /usr/bin/python3 ${PLOT} ${WORK}/run --trial 1 --times 5,15.5,18 --out ${WORK}/fig --prefix t
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "plot_run.py failed: ${err}")
endif()
foreach(name t_trajectories t_h1 t_detector)
  foreach(ext png svg)
    if(NOT EXISTS ${WORK}/fig/${name}.${ext})
      message(FATAL_ERROR "missing figure ${name}.${ext}")
    endif()
  endforeach()
endforeach()
file(REMOVE_RECURSE ${WORK})
