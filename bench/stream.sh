# Bounded memory (issue 19): tools streamed in bands against the same tool in memory and
# against a streaming peer. Alternating runs, medians of BENCH_RUNS; peak memory by GNU time.
# Each tool family's cases are one function: mkmip_cases, stream_io_cases (bakes, mknormal, mksat).
set -euo pipefail
. "$(dirname "$0")/lib.sh"
W=$PARVO_BENCH_WORK/stream
mkdir -p "$W"
cd "$W"
B=$PARVO_BIN
cases=()

# mkmip: 8192² RGB 8-bit PNG -> zip .tx, streamed and in memory (the same bytes), against vips'
# pyramid TIFF (libvips streams its pyramid too: the issue's peer).
mkmip_cases() {
  if [ ! -s rgb8192.png ]; then
    oiiotool --pattern checker:width=61:height=61:color1=0.9,0.6,0.3:color2=0.1,0.2,0.4 8192x8192 3 \
      --pattern noise:type=uniform:min=-0.05:max=0.05 8192x8192 3 --add -d uint8 -o rgb8192.png
  fi
  local on="$B/mkmip -q rgb8192.png -o on.tx --streaming on" off="$B/mkmip -q rgb8192.png -o off.tx --streaming off"
  cases+=("$(bench_pair "stream mkmip 8192² RGB png -> tx (zip): streamed vs in memory" "mkmip --streaming off" "$on" "$off")")
  if command -v vips >/dev/null; then
    local vips="vips tiffsave rgb8192.png peer.tif --tile --pyramid --compression deflate"
    cases+=("$(bench_pair "stream mkmip 8192² RGB png -> tx (zip): streamed" "vips tiffsave --tile --pyramid" "$on" "$vips")")
    cases+=("$(bench_pair "stream mkmip 8192² RGB png -> tx (zip): in memory" "vips tiffsave --tile --pyramid" "$off" "$vips")")
  fi
  cmp -s on.tx off.tx || { echo "bench: streamed and in-memory .tx differ" >&2; return 1; }
}

# One run's seconds and peak MiB: "S MIB".
run_once() {
  local t0 t1 kib
  t0=$(date +%s.%N)
  /usr/bin/time -f '%M' -o "$W/time.kib" bash -c "$1" >/dev/null 2>&1 || { echo "bench: failed: $1" >&2; return 1; }
  t1=$(date +%s.%N)
  kib=$(tail -n 1 "$W/time.kib")
  echo "$(echo "$t1 - $t0" | bc -l) $(echo "$kib / 1024" | bc -l)"
}

# stream_rate CASE CMD PIXELS REF_S_PER_GPIX [TARGET_MIB]: one run of CMD (a 32768² case:
# minutes, so one), its peak and seconds per gigapixel against the 8192² rate REF (ratio = this
# rate / REF's; the issue asks for <= 1.5) and the peak target (1 GiB unless given).
stream_rate() {
  local name=$1 cmd=$2 px=$3 ref=$4 target=${5:-1024} s m rate
  read -r s m < <(run_once "$cmd")
  rate=$(echo "$s / ($px / 1000000000)" | bc -l)
  printf '{"case": "%s", "ours_s": %.3f, "ours_peak_mib": %.1f, "s_per_gpix": %.3f, "s_per_gpix_8192": %.3f, "rate_ratio": %.3f, "peak_target_mib": %d}' \
    "$name" "$s" "$m" "$rate" "$ref" "$(echo "$rate / $ref" | bc -l)" "$target"
}

# Seconds per gigapixel of CMD on an 8192² image: the median of BENCH_RUNS runs.
rate_8192() {
  local i ts=()
  for ((i = 0; i < BENCH_RUNS; i++)); do ts+=("$(wall bash -c "$1")"); done
  echo "$(printf '%s\n' "${ts[@]}" | median) / (8192 * 8192 / 1000000000)" | bc -l
}

# bake-marble, mknormal, mksat (streamio's): the bench's 32768² half RGB input made by a
# streaming bake (6 GiB of pixels; bake-noise bakes one channel, the marble ramp three), then
# mknormal streaming it into a half normal map, each within 1 GiB, and their 8192² rates for
# comparison; at 8192² the streamed and in-memory mknormal side by side (the same bytes).
# mksat streams its exact64 fixed-point table of a one-channel 16384² half bake (large_cases
# has the 32768² RGBA one).
stream_io_cases() {
  local bake="$B/bake-marble -q -d half --streaming on"
  local normal="$B/mknormal -q --streaming on -e signed"
  [ -s m8192.exr ] || $bake -r 8192 -o m8192.exr
  local rb rn
  rb=$(rate_8192 "$bake -r 8192 -o b8192.exr")
  rn=$(rate_8192 "$normal m8192.exr -o n8192.exr")
  cases+=("$(stream_rate "stream bake-marble 32768² half RGB exr (streamed)" "$bake -r 32768 -o m32768.exr" \
    $((32768 * 32768)) "$rb")")
  cases+=("$(stream_rate "stream mknormal 32768² half RGB exr -> signed half exr (streamed)" \
    "$normal m32768.exr -o n32768.exr" $((32768 * 32768)) "$rn")")
  rm -f m32768.exr n32768.exr
  local sat="$B/mksat -q --streaming on"
  [ -s g8192.exr ] || $B/bake-noise -q -d half -r 8192 -o g8192.exr
  $B/bake-noise -q -d half --streaming on -r 16384 -o g16384.exr
  cases+=("$(stream_rate "stream mksat 16384² half Y exr -> exact64 table (streamed)" "$sat g16384.exr -o s16384.exr" \
    $((16384 * 16384)) "$(rate_8192 "$sat g8192.exr -o s8192.exr")")")
  rm -f g16384.exr s16384.exr s8192.exr
  cases+=("$(bench_pair "stream mknormal 8192² half RGB exr: streamed vs in memory" "mknormal --streaming off" \
    "$normal m8192.exr -o on.exr" "$B/mknormal -q --streaming off -e signed m8192.exr -o off.exr")")
  cmp -s on.exr off.exr || { echo "bench: streamed and in-memory normals differ" >&2; return 1; }
}

# The issue's largest files, made by a streaming writer (bench/stream_gen, RowWriter in bands):
# a 32768² RGBA half EXR (8 GiB of pixels) into MIP .exr and .tx, mknormal and mksat (its exact64
# table: 32 GiB of entries, about 13 GB in PXR24: the disk must have room), and a 65536²
# one-channel 8-bit TIFF (4 GiB) into .tx within 512 MiB. One run each, against the same
# command's 8192² rate on the generator's 8192² file.
large_cases() {
  local gen=$PARVO_BENCH_BIN/stream_gen px=$((32768 * 32768))
  [ -s g8192.rgba.exr ] || $gen 8192 8192 4 half g8192.rgba.exr >/dev/null
  cases+=("$(stream_rate "stream stream_gen 32768² RGBA half exr (RowWriter)" "$gen 32768 32768 4 half g32768.exr" \
    $px "$(rate_8192 "$gen 8192 8192 4 half gen8192.exr")")")
  local mip="$B/mkmip -q --streaming on" normal="$B/mknormal -q --streaming on -e signed" sat="$B/mksat -q --streaming on"
  local out
  for out in exr tx; do
    cases+=("$(stream_rate "stream mkmip 32768² RGBA half exr -> MIP $out (streamed)" "$mip g32768.exr -o big.$out" \
      $px "$(rate_8192 "$mip g8192.rgba.exr -o small.$out")")")
    rm -f big.$out
  done
  cases+=("$(stream_rate "stream mknormal 32768² RGBA half exr -> signed half exr (streamed)" \
    "$normal g32768.exr -o big.exr" $px "$(rate_8192 "$normal g8192.rgba.exr -o small.exr")")")
  rm -f big.exr
  cases+=("$(stream_rate "stream mksat 32768² RGBA half exr -> exact64 table (streamed)" "$sat g32768.exr -o big.exr" \
    $px "$(rate_8192 "$sat g8192.rgba.exr -o small.exr")")")
  rm -f big.exr g32768.exr
  [ -s y8192.tif ] || $gen 8192 8192 1 uint8 y8192.tif >/dev/null
  $gen 65536 65536 1 uint8 y65536.tif >/dev/null
  cases+=("$(stream_rate "stream mkmip 65536² Y 8-bit tif -> tx (streamed)" "$mip y65536.tif -o big.tx" \
    $((65536 * 65536)) "$(rate_8192 "$mip y8192.tif -o small.tx")" 512)")
  rm -f big.tx y65536.tif small.*
}

mkmip_cases
stream_io_cases
large_cases
json_list "${cases[@]}"
