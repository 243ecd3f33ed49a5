# Helpers for bench/*.sh (sourced). A case prints one JSON object; the script prints a list.
#   median_time CMD...      -> median wall seconds of N runs (BENCH_RUNS, default 5)
#   peak_mib CMD...         -> peak resident MiB of one run (GNU time)
#   bench_pair NAME PEER "OURS CMD" "PEER CMD"  -> alternates runs, prints the case object
BENCH_RUNS=${BENCH_RUNS:-5}

wall() {  # seconds for one run of "$@"
  local t0 t1
  t0=$(date +%s.%N)
  "$@" >/dev/null 2>&1 || { echo "bench: failed: $*" >&2; return 1; }
  t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc -l
}

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }

peak_mib() {
  /usr/bin/time -f '%M' "$@" 2>&1 >/dev/null | tail -n 1 | awk '{printf "%.1f", $1/1024}'
}

# bench_pair CASE PEER OURS_CMD PEER_CMD: ours and peer BENCH_RUNS times each, alternating (and who goes first), medians + peaks.
bench_pair() {
  local name=$1 peer=$2 ours=$3 theirs=$4 i to=() tp=()
  for ((i = 0; i < BENCH_RUNS; i++)); do  # who goes first alternates too: no order bias
    if ((i % 2)); then
      tp+=("$(wall bash -c "$theirs")")
      to+=("$(wall bash -c "$ours")")
    else
      to+=("$(wall bash -c "$ours")")
      tp+=("$(wall bash -c "$theirs")")
    fi
  done
  local mo mp po pp
  mo=$(printf '%s\n' "${to[@]}" | median)
  mp=$(printf '%s\n' "${tp[@]}" | median)
  po=$(peak_mib bash -c "$ours")
  pp=$(peak_mib bash -c "$theirs")
  printf '{"case": "%s", "ours_s": %.4f, "peer": "%s", "peer_s": %.4f, "ratio": %.3f, "ours_peak_mib": %s, "peer_peak_mib": %s}' \
    "$name" "$mo" "$peer" "$mp" "$(echo "$mp / $mo" | bc -l)" "$po" "$pp"
}

# json_list: joins the objects given as arguments into a JSON list on stdout.
json_list() {
  local first=1
  echo "["
  for o in "$@"; do
    [ $first = 1 ] || echo ","
    first=0
    echo "  $o"
  done
  echo "]"
}

# make_library DIR S: the asset library of issue 20 in DIR (once; DIR/.made marks it), every
# size divided by S: 16 sRGB PNG albedos (2048²), 8 16-bit height TIFFs and 8 half EXRs
# (4096²) and a 10-tile UDIM set (2048² PNGs), deterministic. library_rules: its rules file.
make_library() {
  local d=$1 a=$((2048 / $2)) b=$((4096 / $2)) i t
  [ -e "$d/.made" ] && return 0
  mkdir -p "$d"
  for i in $(seq -w 1 16); do
    oiiotool --pattern "noise:type=uniform:seed=$i" "${a}x${a}" 3 --blur 3x3 -d uint8 -o "$d/rock${i}_albedo.png"
  done
  for i in $(seq 1 8); do
    oiiotool --pattern "noise:type=gaussian:mean=0.5:stddev=0.1:seed=$((100 + i))" "${b}x${b}" 1 --blur 9x9 -d uint16 \
      -o "$d/cliff${i}_height.tif"
    oiiotool --pattern "noise:type=uniform:seed=$((200 + i))" "${b}x${b}" 3 -d half -o "$d/sky${i}.exr"
  done
  for t in $(seq 1001 1010); do
    oiiotool --pattern "noise:type=uniform:seed=$t" "${a}x${a}" 3 --blur 3x3 -d uint8 -o "$d/terrain_albedo.$t.png"
  done
  touch "$d/.made"
}

library_rules() {
  cat <<'J'
{"rules": [
  {"match": "*_height.*", "tool": "mkmip", "options": ["--bumpslopes", "-d", "half"], "output": "{stem}.tx"},
  {"match": "*.exr", "tool": "mkmip", "options": ["--filter", "lanczos3"], "output": "{stem}.exr"},
  {"match": "*_albedo.*", "tool": "mkmip", "output": "{stem}.tx"}]}
J
}
