#!/usr/bin/env bash
# mksat's core against OpenCV's cv::integral, in one process (bench/sat.cpp): 4096² and 8192²,
# 1 and 4 channels, 8-bit and float input; medians of alternating runs; peak memory of each
# side from separate runs under GNU time. Prints the JSON list of case objects.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/lib.sh"
prog=${PARVO_BENCH_BIN:?}/sat
work=${PARVO_BENCH_WORK:-/tmp}
"$prog" --runs "${BENCH_RUNS:-7}" > "$work/sat.cases.json"
python3 - "$work/sat.cases.json" "$prog" <<'PY'
import json, subprocess, sys
cases = json.load(open(sys.argv[1]))
def peak(name, side):
    r = subprocess.run(["/usr/bin/time", "-f", "%M", sys.argv[2], "--only", name, side],
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, check=True)
    return round(int(r.stderr.strip().splitlines()[-1]) / 1024, 1)
for c in cases:
    c["ours_peak_mib"] = peak(c["case"], "ours")
    c["peer_peak_mib"] = peak(c["case"], "opencv")
json.dump(cases, sys.stdout, indent=2)
print()
PY
