# SPDX-License-Identifier: MIT
# The MuJoCo plant's cost per simulated second (only where MuJoCo is found).
if(TARGET earshot_hal_host_mujoco)
  earshot_add_bench(mujoco_plant_bench SOURCES mujoco_plant_bench.cpp LIBS earshot_hal_host_mujoco
                    SMOKE mujoco_plant_bench_smoke --repeats 1 --seconds 2)
endif()
