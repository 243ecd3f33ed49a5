# An asset library in one command (issue 20): 16 sRGB PNG albedos (2048²), 8 16-bit height TIFFs
# (4096², to bump-slope MIPs), 8 half EXRs (4096², to Lanczos-3 MIP EXRs) and a 10-tile UDIM set
# (2048² PNGs), made deterministically here. parvo builds it with one mkmip command per kind
# of file (the files of each run concurrently), and with texbuild --rules + ninja; the peer is
# maketx once per file, two at a time (xargs -P 2), with the same settings. Each reports wall
# and CPU seconds, peak memory (GNU time: the largest process) and output bytes; then a second
# -u run and a second ninja run, which must do nothing; then a ninja build through --cache and a
# warm one from that cache into an empty assets folder (warm_of_cold: its wall over the cold
# ninja build's). BENCH_LIBRARY_SCALE=N divides every size by N (a quick run: 4);
# BENCH_LIBRARY_RUNS (default 1) repeats the timed builds (medians).
# parvo's bump slopes are rounded to half (-d half: 16-bit IEEE floats in the TIFF, half the
# bytes of float): maketx keeps the height's 16-bit integers (and clamps negative slopes to 0).
set -euo pipefail
. "$(dirname "$0")/lib.sh"
S=${BENCH_LIBRARY_SCALE:-1}
RUNS=${BENCH_LIBRARY_RUNS:-1}
CAP=${BENCH_LIBRARY_MAX_MEMORY:-4G}
W=$PARVO_BENCH_WORK/library-$S
B=$PARVO_BIN
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$W"
cd "$W"
make_library lib "$S"
library_rules >rules.json
# time_run NAME CMD: wall, user+sys CPU and peak MiB of one run, as JSON fields.
time_run() {
  local name=$1
  shift
  /usr/bin/time -f '%e %U %S %M' -o "$W/time.txt" bash -c "$*" >/dev/null 2>"$W/$name.err" ||
    { echo "bench: failed: $*: $(tail -3 "$W/$name.err")" >&2; return 1; }
  read -r e u s m <"$W/time.txt"
  awk -v n="$name" -v e="$e" -v u="$u" -v s="$s" -v m="$m" \
    'BEGIN { printf "\"%s_s\": %.2f, \"%s_cpu_s\": %.2f, \"%s_peak_mib\": %.1f", n, e, n, u + s, n, m / 1024 }'
}
bytes() { du -sb "$1" | cut -f1; }
ours="rm -rf one && $B/mkmip -q lib/*_albedo.png 'lib/terrain_albedo.<UDIM>.png' -o one/ --format tx --max-memory $CAP &&
  $B/mkmip -q --bumpslopes -d half lib/*_height.tif -o one/ --format tx --max-memory $CAP &&
  $B/mkmip -q -f lanczos3 lib/*.exr -o one/ --max-memory $CAP"
update="$B/mkmip -q -u lib/*_albedo.png 'lib/terrain_albedo.<UDIM>.png' -o one/ --format tx --max-memory $CAP &&
  $B/mkmip -q -u --bumpslopes -d half lib/*_height.tif -o one/ --format tx --max-memory $CAP &&
  $B/mkmip -q -u -f lanczos3 lib/*.exr -o one/ --max-memory $CAP"
graph="rm -rf ninja && $B/texbuild -q --rules rules.json lib -o ninja/build.ninja && ninja -C ninja"
# maketx: the same settings, one file per process, two at a time.
peer="rm -rf peer && mkdir peer && {
  ls lib/*_albedo*.png | xargs -P 2 -I{} sh -c 'maketx {} -o peer/\$(basename {} .png).tx';
  ls lib/*_height.tif | xargs -P 2 -I{} sh -c 'maketx --bumpslopes {} -o peer/\$(basename {} .tif).tx';
  ls lib/*.exr | xargs -P 2 -I{} sh -c 'maketx --filter lanczos3 {} -o peer/\$(basename {})'; }"
best() {  # best NAME CMD: the run with the median wall time of RUNS
  local i out=()
  for ((i = 0; i < RUNS; i++)); do out+=("$(time_run "$@")"); done
  printf '%s\n' "${out[@]}" | sort -t: -k2 -g | sed -n "$(((RUNS + 1) / 2))p"
}
o=$(best one "$ours")
u=$(time_run update "$update")
g=$(best graph "$graph")
n=$(time_run noop "ninja -C ninja")
# The shared cache (--cache): a cold ninja build that fills it, then a fresh graph into an empty
# assets folder served from it (the issue's target: at most 5% of the cold wall), whose assets
# must be the uncached build's bytes.
cold="rm -rf cached cache && $B/texbuild -q --rules rules.json lib -o cached/build.ninja --cache cache && ninja -C cached"
warm="rm -rf warm && $B/texbuild -q --rules rules.json lib -o warm/build.ninja --cache cache && ninja -C warm"
c=$(time_run cold_cache "$cold")
w=$(time_run warm "$warm")
same=$(diff -rq ninja/assets warm/assets >/dev/null && echo true || echo false)
p=$(best peer "$peer")
ns=$(ninja -C ninja -n | tail -1)
files=$(find lib -type f ! -name .made | wc -l)
obj="{\"case\": \"library $files files (scale 1/$S): mkmip, one command per kind\", \"peer\": \"maketx per file, xargs -P 2\""
obj="$obj, $o, $u, $g, $n, $p, \"ours_bytes\": $(bytes one), \"graph_bytes\": $(bytes ninja/assets), \"peer_bytes\": $(bytes peer)"
obj="$obj, \"ours_s\": $(echo "$o" | sed 's/.*"one_s": \([0-9.]*\).*/\1/'), \"peer_s\": $(echo "$p" | sed 's/.*"peer_s": \([0-9.]*\).*/\1/')"
obj="$obj, $c, $w, \"warm_identical\": $same, \"cache_bytes\": $(bytes cache)"
obj="$obj, \"max_memory\": \"$CAP\", \"ninja_second_run\": \"$ns\"}"
obj=$(python3 -c "import json,sys; c=json.loads(sys.argv[1]); c['ratio']=round(c['peer_s']/c['ours_s'],3); c['warm_of_cold']=round(c['warm_s']/c['graph_s'],4); print(json.dumps(c))" "$obj")
echo "bench: $obj" >&2
json_list "$obj"
