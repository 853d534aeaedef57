#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Wall time of N trials of a MuJoCo scenario with elliptical-plus on all cores, and the simulated
# time they cover: tools/bench/plant/mujoco_trials.sh EARSHOT_SIM SCENARIO N
set -euo pipefail
sim="$1"; scenario="$2"; trials="$3"
json="$(mktemp)"
trap 'rm -f "$json"' EXIT
start=$(date +%s.%N)
"$sim" run "$scenario" --trials "$trials" --seed 1 --detector paper --controller elliptical-plus --json "$json" > /dev/null
end=$(date +%s.%N)
python3 - "$json" "$start" "$end" "$trials" "$(nproc)" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
start, end, n, cores = float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
per = d["controllers"]["elliptical-plus"]["per_trial"]
simulated = sum(t["completion_time_s"] for t in per)
wall = end - start
print(f"mujoco trials: {n} trials of {d['scenario']} (elliptical-plus) in {wall:.1f} s wall on {cores} cores; "
      f"{simulated:.0f} s simulated, {1000.0 * wall * cores / simulated:.2f} ms of core time per simulated second")
PY
