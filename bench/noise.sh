#!/usr/bin/env bash
# Noise throughput against libnoise: 3D gradient noise, 1 and 8 octaves on a plane slice and at
# scattered points (single thread), and a 4096² 8-octave marble bake on 2 threads.
# bench/noise.cpp runs one side of one case per process (its own peak memory) and reports the
# median of BENCH_RUNS repetitions.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/lib.sh"
bin=${PARVO_BENCH_BIN:?run through scripts/bench}/noise
runs=${BENCH_RUNS:-5}

field() { python3 -c "import json,sys; print(json.loads(sys.argv[1])[sys.argv[2]])" "$1" "$2"; }

cases=()
for c in rows1 rows8 scattered1 marble; do
  r=$runs
  [ "$c" = marble ] && r=$(( runs < 3 ? runs : 3 ))
  ours=$("$bin" "$c" ours "$r")
  peer=$("$bin" "$c" peer "$r")
  cases+=("$(python3 - "$c" "$ours" "$peer" <<'PY'
import json, sys
name, o, p = sys.argv[1], json.loads(sys.argv[2]), json.loads(sys.argv[3])
label = {"rows1": "gradient noise 1 octave, 1024² slice, 1 thread",
         "rows8": "gradient fBm 8 octaves, 1024² slice, 1 thread",
         "scattered1": "gradient noise 1 octave, 2^20 scattered points, 1 thread",
         "marble": "marble 4096² 8 octaves + ramp to RGB8, 2 threads"}[name]
case = {"case": "noise: " + label, "ours_s": round(o["seconds"], 4), "peer": "libnoise",
        "peer_s": round(p["seconds"], 4), "ratio": round(p["seconds"] / o["seconds"], 3),
        "ours_peak_mib": round(o["peak_mib"], 1), "peer_peak_mib": round(p["peak_mib"], 1),
        "samples": o["samples"], "threads": o["threads"],
        "ours_samples_per_s": round(o["samples"] / o["seconds"]),
        "peer_samples_per_s": round(p["samples"] / p["seconds"]),
        "ours_noise_evals_per_s_per_thread": round(o["evaluations"] / o["seconds"] / o["threads"]),
        "peer_noise_evals_per_s_per_thread": round(p["evaluations"] / p["seconds"] / p["threads"]),
        "ours_cpu_s": round(o["cpu_seconds"], 4), "peer_cpu_s": round(p["cpu_seconds"], 4),
        "ratio_cpu": round(p["cpu_seconds"] / o["cpu_seconds"], 3),
        "ours_max_err_vs_double": o.get("max_err_vs_double")}
print(json.dumps(case))
PY
)")
done
json_list "${cases[@]}"
