#!/bin/sh
# SPDX-License-Identifier: MIT
# Reproduces every figure of docs/performance.md: the host loop benchmark (Markdown + JSON), the
# Cortex-M4 loop benchmark under QEMU (-icount shift=0), and the cost-vs-m plot with its fits.
# usage: tools/bench/perf/run_loop_perf.sh [HOST_BUILD_DIR] [MCU_BUILD_DIR] [OUT_DIR]
#   defaults: build/host-release build/mcu-m4 build/perf (build them first:
#   cmake --workflow --preset host-release; cmake --workflow --preset mcu-m4)
set -eu
root=$(cd "$(dirname "$0")/../../.." && pwd)
host=${1:-$root/build/host-release}
mcu=${2:-$root/build/mcu-m4}
out=${3:-$root/build/perf}
bench=$host/bin/loop_bench
elf=$mcu/bin/fw_bench_loop.elf
[ -x "$bench" ] || { echo "run_loop_perf.sh: $bench: not built (cmake --build $host --target loop_bench)" >&2; exit 2; }
[ -f "$elf" ] || { echo "run_loop_perf.sh: $elf: not built (cmake --build $mcu --target fw_bench_loop)" >&2; exit 2; }
mkdir -p "$out"
echo "load before: $(cat /proc/loadavg)" >&2
"$bench" --json "$out/loop.json" > "$out/loop.md.tmp" && mv "$out/loop.md.tmp" "$out/loop.md"
qemu-system-arm -M mps2-an386 -nographic -monitor none -serial none -icount shift=0,sleep=off \
  -chardev stdio,id=sh0,mux=off -semihosting-config enable=on,target=native,chardev=sh0 \
  -kernel "$elf" > "$out/fw_bench_loop.txt.tmp" && mv "$out/fw_bench_loop.txt.tmp" "$out/fw_bench_loop.txt"
/usr/bin/python3 "$root/tools/bench/perf/plot_loop_cost.py" --host "$out/loop.json" \
  --target "$out/fw_bench_loop.txt" --out "$root/docs/figures/loop_cost_vs_m" > "$out/fits.md"
cat "$out/loop.md" "$out/fw_bench_loop.txt" "$out/fits.md"
