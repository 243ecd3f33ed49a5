# The asset library of issue 20 (bench/lib.sh make_library) built on a one-node SLURM cluster
# (scripts/slurm-cluster, started and stopped here) against the same graph through Ninja (issue
# 21's target: SLURM's wall within 1.25x Ninja's plus the per-job submit cost, stated here).
# Ninja runs at its default -j (cores + 2) with each tool on all cores; SLURM runs jobs of one
# CPU (--cpus-per-job 1), two a core (the test cluster's OverSubscribe=FORCE:2). The submit
# cost is submit.sh without --wait with every job held (SBATCH_HOLD: all the sbatch calls,
# nothing run; then cancelled), divided by the job count. Both builds must give
# byte-identical files. Then scripts/job-peaks runs every job alone under GNU time: predicted
# against measured peak per job, and the largest error. The machine's load average before each
# build is recorded. BENCH_LIBRARY_SCALE=N divides every size by N (4: a quick run).
set -euo pipefail
. "$(dirname "$0")/lib.sh"
S=${BENCH_LIBRARY_SCALE:-1}
W=$PARVO_BENCH_WORK/cluster-$S
B=$PARVO_BIN
root=$(cd "$(dirname "$0")/.." && pwd)
command -v sbatch >/dev/null || { echo "bench: cluster: slurm-wlm not installed (PARVO_SLURM_DEPS=1 scripts/bootstrap)" >&2; exit 1; }
mkdir -p "$W"
cd "$W"
make_library "$PARVO_BENCH_WORK/library-$S/lib" "$S"
lib=$PARVO_BENCH_WORK/library-$S/lib
library_rules >rules.json
C=$(mktemp -d /tmp/parvo-bench-slurm-XXXXXX)
trap '"$root/scripts/slurm-cluster" stop "$C"; rm -rf "$C"' EXIT
"$root/scripts/slurm-cluster" start "$C" >&2
export SLURM_CONF=$C/slurm.conf
load() { cut -d' ' -f1 /proc/loadavg; }
now() { date +%s.%N; }

# Ninja, cold.
rm -rf ninja && "$B/texbuild" -q --rules rules.json "$lib" -o ninja/build.ninja
l_ninja=$(load)
t0=$(now)
ninja -C ninja >/dev/null
t1=$(now)
ninja_s=$(echo "$t1 - $t0" | bc -l)

# SLURM: the submit cost alone (jobs held so none runs while sbatch is timed), then the build.
rm -rf slurm && "$B/texbuild" -q --rules rules.json "$lib" -o slurm/submit.sh --format slurm
jobs=$(grep -c '^job ' slurm/submit.sh)
t0=$(now)
SBATCH_HOLD=1 slurm/submit.sh >held.txt
t1=$(now)
submit_s=$(echo "$t1 - $t0" | bc -l)
scancel $(cut -d' ' -f1 held.txt)
while [ -n "$(squeue -h -o %i)" ]; do sleep 0.5; done
rm -rf slurm/assets
l_slurm=$(load)
t0=$(now)
slurm/submit.sh --wait >slurm.txt || { echo "bench: cluster: the SLURM build failed: $(tail -3 slurm.txt)" >&2; exit 1; }
t1=$(now)
slurm_s=$(echo "$t1 - $t0" | bc -l)
same=0
for f in $(cd ninja/assets && find . -type f); do
  cmp -s "ninja/assets/$f" "slurm/assets/$f" || { echo "bench: cluster: $f differs between ninja and SLURM" >&2; exit 1; }
  same=$((same + 1))
done

# Predicted against measured peak memory, every job alone.
rm -rf peaks && "$B/texbuild" -q --rules rules.json "$lib" -o peaks/graph.json --format json
"$root/scripts/job-peaks" peaks/graph.json --json peaks.json >peaks.txt
cat peaks.txt >&2
python3 - "$S" "$jobs" "$ninja_s" "$slurm_s" "$submit_s" "$same" "$l_ninja" "$l_slurm" "$(nproc)" peaks.json <<'PY'
import json, sys
s, jobs, ninja, slurm, submit, same, l_ninja, l_slurm, cores, peaks = sys.argv[1:]
jobs, ninja, slurm, submit = int(jobs), float(ninja), float(slurm), float(submit)
rows = json.load(open(peaks))
err = [(r["predicted_bytes"] - r["measured_bytes"]) / r["measured_bytes"] for r in rows]
target = 1.25 * ninja + submit
case = {"case": f"cluster: library {jobs} jobs (scale 1/{s}): SLURM on one node against Ninja",
        "ours_s": round(slurm, 2), "peer": "ninja (same graph)", "peer_s": round(ninja, 2),
        "ratio": round(ninja / slurm, 3), "submit_s": round(submit, 2), "submit_per_job_s": round(submit / jobs, 4),
        "target_s": round(target, 2), "within_target": slurm <= target, "identical_files": int(same),
        "cores": int(cores), "load_before_ninja": float(l_ninja), "load_before_slurm": float(l_slurm),
        "prediction_max_abs_error": round(max(abs(e) for e in err), 3),
        "predictions": [{"job": r["job"], "predicted_mib": round(r["predicted_bytes"] / 2**20, 1),
                         "measured_mib": round(r["measured_bytes"] / 2**20, 1)} for r in rows]}
print(json.dumps([case], indent=1))
print(f"bench: cluster: SLURM {slurm:.2f} s, Ninja {ninja:.2f} s, submit {submit:.2f} s ({submit / jobs * 1000:.0f} ms/job),"
      f" target {target:.2f} s: {'met' if slurm <= target else 'MISSED'}; predictions within"
      f" {100 * case['prediction_max_abs_error']:.0f}%", file=sys.stderr)
PY
