# Bounded memory (issue 19): tools streamed in bands against the same tool in memory and
# against a streaming peer. Alternating runs, medians of BENCH_RUNS; peak memory by GNU time.
# Each helper's cases are one function (mkmip here; mksat/mknormal beside it).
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

mkmip_cases
json_list "${cases[@]}"
