# texbuild's predicted peak memory per job (the JSON graph's peak_bytes, SLURM's --mem, the
# Ninja pools) against GNU time's maximum resident set, within ±25%, on a small library that
# has every kind of job the rules make (albedo, bump slopes, half EXR, RGBA raw, normal map,
# UDIM set, mknormal, mksat) and on two data scenes' graphs (a bake and the mkmip of what it
# makes, a sat table); then --max-memory's pools keep the jobs that can run at once within the budget.
. "$(dirname "$0")/../lib/common.sh"
[ -x /usr/bin/time ] || { echo "SKIPPED: GNU time (/usr/bin/time) not installed"; exit 77; }
peaks=$PARVO_SOURCE_DIR/scripts/job-peaks
mkdir -p "$T/lib"
oiiotool --pattern noise:seed=1 1024x1024 3 --blur 3x3 -d uint8 -o "$T/lib/rock_albedo.png"
oiiotool --pattern noise:seed=2 1024x1024 1 --blur 9x9 -d uint16 -o "$T/lib/cliff_height.tif"
oiiotool --pattern noise:seed=3 1024x1024 3 -d half -o "$T/lib/sky.exr"
oiiotool --pattern noise:seed=4 512x512 4 -d uint8 -o "$T/lib/moss_rough.png"
oiiotool --pattern noise:seed=5 512x512 3 -d uint8 -o "$T/lib/moss_normal.png"
oiiotool --pattern noise:seed=6 512x512 1 -d uint16 -o "$T/lib/dune_bump.tif"
oiiotool --pattern noise:seed=7 512x512 3 -d uint8 -o "$T/lib/wall_sum.png"
for t in 1001 1002 1003; do oiiotool --pattern noise:seed=$t 512x512 3 -d uint8 -o "$T/lib/set_albedo.$t.png"; done
cat >"$T/rules.json" <<'J'
{"rules": [
  {"match": "*_height.*", "tool": "mkmip", "options": ["--bumpslopes", "-d", "half"], "output": "{stem}.tx"},
  {"match": "*_bump.*", "tool": "mknormal", "output": "{stem}.normal.exr"},
  {"match": "*_sum.*", "tool": "mksat", "options": ["--texture"], "output": "{stem}.sat.exr"},
  {"match": "*_normal.*", "tool": "mkmip", "options": ["--normal-map"], "output": "{stem}.exr"},
  {"match": "*_rough.*", "tool": "mkmip", "options": ["--colorspace", "raw", "--filter", "lanczos3"], "output": "{stem}.tx"},
  {"match": "*.exr", "tool": "mkmip", "options": ["--filter", "lanczos3"], "output": "{stem}.exr"},
  {"match": "*_albedo.*", "tool": "mkmip", "output": "{stem}.tx"}]}
J
expect_status 0 texbuild --rules "$T/rules.json" "$T/lib" -o "$T/lib_graph/graph.json" --format json
"$peaks" "$T/lib_graph/graph.json" --tolerance 0.25 >"$T/lib_peaks.txt" 2>&1 && ok ||
  fail "library predictions: $(cat "$T/lib_peaks.txt")"
[ "$(grep -c "predicted" "$T/lib_peaks.txt")" = 8 ] && ok || fail "want 8 jobs measured: $(cat "$T/lib_peaks.txt")"
for scene in vase_marble brick_sat; do
  expect_status 0 texbuild "$PARVO_SOURCE_DIR/data/scenes/$scene.json" -o "$T/$scene/graph.json" --format json
  "$peaks" "$T/$scene/graph.json" --tolerance 0.25 >"$T/$scene.txt" 2>&1 && ok || fail "$scene predictions: $(cat "$T/$scene.txt")"
done
grep -q "^bake-noise" "$T/vase_marble.txt" && grep -q "^mksat" "$T/brick_sat.txt" && ok || fail "a scene lacks its bake or mksat job"

# Pools: the jobs that can run at once (each pool's depth × its largest peak) fit the budget.
for budget in 60M 200M 1G; do
  expect_status 0 texbuild --rules "$T/rules.json" "$T/lib" -o "$T/pools_$budget/build.ninja" --max-memory $budget
  python3 - "$T/pools_$budget/build.ninja" "$T/lib_graph/graph.json" $budget <<'PY' && ok || fail "pools for $budget"
import re, sys
ninja, graph, budget = open(sys.argv[1]).read(), __import__("json").load(open(sys.argv[2])), sys.argv[3]
cap = int(budget[:-1]) << {"M": 20, "G": 30}[budget[-1]]
depth = {m[0]: int(m[1]) for m in re.findall(r"^pool (\S+)\n  depth = (\d+)", ninja, re.M)}
peak = {j["outputs"][0].split("/")[-1]: j["peak_bytes"] for j in graph["jobs"]}
size = {}
for out, pool in re.findall(r"^build (\S+?):.*\n  cmd = .*\n  desc = .*\n  pool = (\S+)", ninja, re.M):
    size[pool] = max(size.get(pool, 0), peak[out.split("/")[-1]])
assert set(size) == set(depth) and len(re.findall(r"^  pool = ", ninja, re.M)) == 8, (size, depth)
at_once = sum(depth[p] * size[p] for p in depth)
assert at_once <= cap, (at_once, cap, depth, size)
assert budget != "1G" or max(depth.values()) > 1, depth  # a roomy budget runs jobs side by side
PY
done
(cd / && ninja -C "$T/pools_200M" >"$T/ninja.log" 2>&1) && ok || fail "ninja with pools: $(tail -3 "$T/ninja.log")"
grep -q -- "--max-memory 209715200" "$T/pools_200M/build.ninja" && ok || fail "the regenerate rule drops --max-memory"
expect_status 0 texbuild --rules "$T/rules.json" "$T/lib" -o "$T/tiny/build.ninja" --max-memory 20M
expect_stderr "cliff_height.tx: predicted [0-9]+ MiB, over the whole memory budget"
# Usage errors, before any work.
expect_status 2 texbuild --rules "$T/rules.json" "$T/lib" -o "$T/x/submit.sh" --format slurm --max-memory 1G
expect_stderr "max-memory sets Ninja pools"
expect_status 2 texbuild --rules "$T/rules.json" "$T/lib" -o "$T/x/build.ninja" --cpus-per-job 2
expect_stderr "cpus-per-job is for --format slurm"
expect_no_file "$T/x"
finish
