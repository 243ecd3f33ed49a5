# mknormal against maketx --bumpslopes (whole process: read, convert, write) on the same 4096²
# float height EXR, alternating runs, medians of BENCH_RUNS (>= 5); then the in-memory throughput
# of height_to_normal (bench/normal.cpp), with its error against a double-precision evaluation.
# maketx also MIP-maps its output (it has no flat mode), so mknormal's bumpslopes case is
# followed by mkmip on the result to do the same work; both write uncompressed tiled EXR (zip of
# six float noise channels would dominate both times).
set -euo pipefail
. "$(dirname "$0")/lib.sh"
W=$PARVO_BENCH_WORK/normal
mkdir -p "$W"
cd "$W"
if [ ! -s h4096.exr ]; then
  oiiotool --pattern noise:type=gaussian:mean=0.5:stddev=0.1 4096x4096 1 --blur 9x9 -d float -o h4096.exr
fi
B=$PARVO_BIN
cases=()
obj=$(bench_pair "mknormal bumpslopes 4096² float -> tiled MIP exr" "maketx --bumpslopes" \
  "$B/mknormal -q h4096.exr -o bs.exr --output-kind bumpslopes --compression none && $B/mkmip -q bs.exr -o bs.tx.exr --compression none" \
  "maketx h4096.exr --bumpslopes --compression none -o peer_bs.exr")
echo "bench: $obj" >&2
cases+=("$obj")
obj=$(bench_pair "mknormal normal 4096² float -> half exr (no MIP)" "maketx --bumpslopes" \
  "$B/mknormal -q h4096.exr -o n.exr -e signed --compression none" "maketx h4096.exr --bumpslopes --compression none -o peer_bs.exr")
echo "bench: $obj" >&2
cases+=("$obj")
if [ -x "$PARVO_BENCH_BIN/normal" ]; then
  while IFS= read -r line; do
    echo "bench: $line" >&2
    cases+=("$line")
  done < <("$PARVO_BENCH_BIN/normal" 4096)
fi
json_list "${cases[@]}"
