# SPDX-License-Identifier: MIT
earshot_add_bench(audio_bench SOURCES audio_bench.cpp LIBS earshot_core CLI11::CLI11
                  SMOKE bench_audio_smoke --seconds 1 --passes 1)
earshot_add_bench(doa_bench SOURCES doa_bench.cpp LIBS earshot_core CLI11::CLI11
                  SMOKE bench_doa_smoke --seconds 1 --passes 1)
