# The seams between tools (issue 18): whole-process wall time of each tool whose output parvo
# now writes itself (PNG, TIFF, scanline EXR), against the same tool with OIIO's codecs
# (PARVO_*_OIIO=1: what every tool used before), and the two cross-tool peers of the issue:
# maketx --bumpslopes against mknormal | mkmip, and vips' pyramid TIFF against mkmip .tx.
# Alternating runs, medians of BENCH_RUNS; peak memory by GNU time; output bytes of both, and
# each tool's own read/compute/write seconds from --report (one run, not timed).
set -euo pipefail
. "$(dirname "$0")/lib.sh"
W=$PARVO_BENCH_WORK/seams
mkdir -p "$W"
cd "$W"
[ -s h16.tif ] || oiiotool --pattern noise:type=gaussian:mean=0.5:stddev=0.1 4096x4096 1 --blur 9x9 -d uint16 -o h16.tif
[ -s rgba.exr ] || oiiotool --pattern noise:type=uniform 4096x4096 4 -d half -o rgba.exr
if [ ! -s rgb8192.png ]; then
  oiiotool --pattern checker:width=61:height=61:color1=0.9,0.6,0.3:color2=0.1,0.2,0.4 8192x8192 3 \
    --pattern noise:type=uniform:min=-0.05:max=0.05 8192x8192 3 --add -d uint8 -o rgb8192.png
fi
B=$PARVO_BIN
OIIO_CODECS="PARVO_PNG_OIIO=1 PARVO_TIFF_OIIO=1 PARVO_EXR_OIIO=1"
cases=()
bytes() { stat -c %s "$1"; }
# split REPORT: the tool's own "read/compute/write" seconds, as a JSON fragment.
split() {
  python3 - "$1" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
s = r.get("seconds")
if not isinstance(s, dict):
    s = {"compute": r.get("seconds", 0), "write": r.get("write_seconds", 0), "total": r.get("seconds_total", 0)}
print(", ".join('"%s_s": %.3f' % (k, v) for k, v in s.items() if isinstance(v, (int, float))))
PY
}
add() {  # add CASE_OBJECT OUR_FILE PEER_FILE [REPORT]
  local obj=$1
  obj="${obj%\}}, \"ours_bytes\": $(bytes "$2"), \"peer_bytes\": $(bytes "$3")"
  [ -n "${4:-}" ] && obj="$obj, $(split "$4")"
  obj="$obj}"
  echo "bench: $obj" >&2
  cases+=("$obj")
}
# One tool, parvo's codecs against OIIO's: add_codec CASE OUTPUT_NAME ARGS...
add_codec() {
  local name=$1 out=$2
  shift 2
  local ext=${out##*.}
  obj=$(bench_pair "$name" "same tool, OIIO's codecs" "$B/$* -q -o ours.$ext" "$OIIO_CODECS $B/$* -q -o peer.$ext")
  "$B/$@" -q -o ours.$ext --report rep.json
  add "$obj" ours.$ext peer.$ext rep.json
}
add_codec "seams mknormal 4096² uint16 tif -> 8-bit png" n.png mknormal h16.tif -d uint8
add_codec "seams mknormal 4096² uint16 tif -> 8-bit tif (zip)" n.tif mknormal h16.tif -d uint8
add_codec "seams mknormal 4096² uint16 tif -> 16-bit tif (zip)" n.tif mknormal h16.tif
add_codec "seams mknormal 4096² uint16 tif -> half exr (zip)" n.exr mknormal h16.tif -e signed
add_codec "seams bake-marble 4096² -> png" m.png bake-marble -r 4096
add_codec "seams bake-marble 4096² -> tif (zip)" m.tif bake-marble -r 4096
add_codec "seams bake-marble 4096² -> exr (zip)" m.exr bake-marble -r 4096
add_codec "seams mksat 4096² RGBA half -> exr" s.exr mksat rgba.exr

# Height -> bumpslopes MIP: mkmip --bumpslopes (one command), and a pipe of two parvo tools
# (uncompressed between them), against maketx's one command. maketx keeps the input's uint16
# (negative slopes clamp to 0); parvo writes float by default, so its file is larger for correct
# values and its zip has 2x the bytes to deflate; -d half (16-bit IEEE floats in the TIFF) has
# maketx's byte count to deflate. The last case compares both uncompressed.
obj=$(bench_pair "seams bumpslopes 4096² uint16: mkmip --bumpslopes -> tx (zip)" "maketx --bumpslopes" \
  "$B/mkmip -q --bumpslopes h16.tif -o ours.tx" "maketx --bumpslopes h16.tif -o peer.tx")
add "$obj" ours.tx peer.tx
obj=$(bench_pair "seams bumpslopes 4096² uint16: mkmip --bumpslopes -d half -> tx (zip)" "maketx --bumpslopes" \
  "$B/mkmip -q --bumpslopes -d half h16.tif -o ours.tx" "maketx --bumpslopes h16.tif -o peer.tx")
add "$obj" ours.tx peer.tx
obj=$(bench_pair "seams bumpslopes 4096² uint16: mknormal piped into mkmip -> tx (zip)" "maketx --bumpslopes" \
  "$B/mknormal -q h16.tif --output-kind bumpslopes -o - | $B/mkmip -q - --colorspace raw -o ours.tx" \
  "maketx --bumpslopes h16.tif -o peer.tx")
add "$obj" ours.tx peer.tx
obj=$(bench_pair "seams bumpslopes 4096² uint16: mkmip --bumpslopes -> tx (none)" "maketx --bumpslopes --compression none" \
  "$B/mkmip -q --bumpslopes h16.tif -o ours.tx --compression none" \
  "maketx --bumpslopes h16.tif -o peer.tx --compression none")
add "$obj" ours.tx peer.tx

# 8192² RGB 8-bit PNG -> zip pyramid TIFF, against vips (the issue's command line).
if command -v vips >/dev/null; then
  obj=$(bench_pair "seams mkmip 8192² RGB png -> tx (zip)" "vips tiffsave --tile --pyramid" \
    "$B/mkmip -q rgb8192.png -o ours.tx" \
    "vips tiffsave rgb8192.png peer.tif --tile --pyramid --compression deflate")
  "$B/mkmip" -q rgb8192.png -o ours.tx --report rep.json
  add "$obj" ours.tx peer.tif rep.json
fi
json_list "${cases[@]}"
