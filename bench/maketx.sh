# parvo-maketx against maketx on the command lines studios run (issue 23), and what each mkmip
# option of maketx's costs over plain mkmip, at 4096²: whole-process wall time, alternating
# runs, medians of BENCH_RUNS. "ratio" is peer time / ours: for an option, plain mkmip's time
# over the time with the option (below 1: it costs; 1/ratio - 1 is its cost).
set -euo pipefail
. "$(dirname "$0")/lib.sh"
W=$PARVO_BENCH_WORK/maketx
mkdir -p "$W"
cd "$W"
if [ ! -s rgba4096.exr ]; then
  oiiotool --pattern checker:width=61:height=61 4096x4096 3 --pattern noise:type=gaussian:mean=0:stddev=0.1 4096x4096 3 \
    --add --ch R,G,B,A=1.0 -d half -o rgba4096.exr
  oiiotool --pattern checker:width=61:height=61 4096x2048 3 --pattern fill:top=4,4,4:bottom=0.1,0.1,0.1 4096x2048 3 \
    --mul -d half -o env4096.exr
fi
M=$PARVO_BIN/mkmip
X=$PARVO_BIN/parvo-maketx
cases=()
plain="$M -q rgba4096.exr -o plain.exr"
for opt in "--highlight-compression -f lanczos3|-f lanczos3" "--tile 64x32|" "--detect constant" "--detect opaque" "--detect monochrome" "--channels 3" "--channel-names X,Y,Z,A" \
  "--attrib project=demo" "--sharpen 0.5 -f lanczos3|-f lanczos3"; do
  IFS='|' read -r opt base <<<"$opt|"
  obj=$(bench_pair "maketx: mkmip $opt, cost over mkmip $base" "mkmip" "$M -q rgba4096.exr -o opt.exr $opt" "$plain $base")
  echo "bench: $obj" >&2
  cases+=("$obj")
done
obj=$(bench_pair "maketx: mkmip --prman to TIFF, cost over plain mkmip to TIFF" "mkmip" "$M -q rgba4096.exr -o opt.tx --prman" \
  "$M -q rgba4096.exr -o plain.tx")
echo "bench: $obj" >&2
cases+=("$obj")
obj=$(bench_pair "maketx: mkmip --latlong, cost over plain mkmip" "mkmip" "$M -q env4096.exr -o opt.exr --latlong" \
  "$M -q env4096.exr -o plain.exr")
echo "bench: $obj" >&2
cases+=("$obj")
# The fingerprint and the statistics are always computed (as maketx does): against an mkmip
# without them (PARVO_BASE_MKMIP, e.g. main's before issue 23), and their share of a run.
if [ -x "${PARVO_BASE_MKMIP:-}" ]; then
  obj=$(bench_pair "maketx: mkmip with fingerprint and statistics, cost over mkmip without" "mkmip" "$plain" \
    "$PARVO_BASE_MKMIP -q rgba4096.exr -o base.exr")
  echo "bench: $obj" >&2
  cases+=("$obj")
fi
$M -q rgba4096.exr -o plain.exr --report rep.json
share=$(python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print(r['source']['seconds'] / r['seconds']['total'])" rep.json)
echo "bench: fingerprint and statistics: $share of mkmip's run" >&2
for line in "--oiio --checknan --filter lanczos3 --unpremult|rgba4096.exr|l3.exr" "--filter lanczos3 --hicomp|rgba4096.exr|hc.exr" "-d half --compression dwaa|rgba4096.exr|dwaa.exr" \
  "--constant-color-detect --opaque-detect --monochrome-detect|rgba4096.exr|detect.tx" "--envlatl|env4096.exr|env.exr" "--prman|rgba4096.exr|prman.tx"; do
  IFS='|' read -r args in out <<<"$line"
  obj=$(bench_pair "maketx: parvo-maketx $args -> ${out##*.}" maketx "$X $args $in -o ours_$out" "maketx $args $in -o peer_$out")
  echo "bench: $obj" >&2
  cases+=("$obj")
done
json_list "${cases[@]}"
