# mkmip against maketx (openimageio-tools) on the same generated inputs and settings: a 4096²
# RGB half EXR and an 8192² RGBA 8-bit PNG, box and Lanczos-3, zip EXR and uncompressed TIFF.
# Alternating runs, medians of BENCH_RUNS (>= 5); peak memory by GNU time; then the per-level
# error of both outputs against mkmip's double-precision direct reference (mkmip --compare).
set -euo pipefail
. "$(dirname "$0")/lib.sh"
W=$PARVO_BENCH_WORK/mkmip
mkdir -p "$W"
cd "$W"
if [ ! -s in4096.exr ]; then
  oiiotool --pattern checker:width=61:height=61 4096x4096 3 --pattern noise:type=gaussian:mean=0:stddev=0.1 4096x4096 3 \
    --add -d half -o in4096.exr
fi
if [ ! -s in8192.png ]; then
  oiiotool --pattern checker:width=61:height=61:color1=0.9,0.6,0.3,1:color2=0.1,0.2,0.4,0.5 8192x8192 4 \
    --pattern noise:type=uniform:min=-0.1:max=0.1 8192x8192 4 --add -d uint8 -o in8192.png
fi
M=$PARVO_BIN/mkmip
max_rmse() {  # max_rmse REPORT KEY: the largest per-level RMSE under KEY
  python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(max(l[sys.argv[2]]['rmse'] for l in d['levels'] if sys.argv[2] in l))" "$1" "$2"
}
cases=()
for input in in4096.exr in8192.png; do
  for filter in box lanczos3; do
    for out in exr tx; do
      comp=zip
      [ $out = tx ] && comp=none
      name="mkmip ${input%.*} $filter -> $out ($comp)"
      ours="$M -q $input -o ours.$out -f $filter --compression $comp"
      dtype=half
      [ "${input##*.}" = png ] && dtype=uint8
      # Same output type for both (maketx writes float TIFF from half input by default).
      peer="maketx $input -o peer.$out --filter $filter --compression $comp -d $dtype"
      obj=$(bench_pair "$name" maketx "$ours" "$peer")
      # Error of both against the same double-precision reference (not timed).
      $M -q "$input" -o ours.$out -f $filter --compression $comp --report rep.json --compare peer.$out
      obj="${obj%\}}, \"ours_max_level_rmse\": $(max_rmse rep.json error), \"peer_max_level_rmse\": $(max_rmse rep.json compare_error)}"
      echo "bench: $obj" >&2
      cases+=("$obj")
    done
  done
done
# maketx builds Lanczos levels as a cascade without range clamping; mkmip's default builds them
# directly (30x lower error). The same construction as maketx's, for the algorithm's speed alone:
for out in exr tx; do
  comp=zip
  [ $out = tx ] && comp=none
  opts="-f lanczos3 --construction cascade --allow-negative --compression $comp"
  obj=$(bench_pair "mkmip in4096 lanczos3 cascade, as maketx -> $out ($comp)" maketx "$M -q in4096.exr -o ours.$out $opts" \
    "maketx in4096.exr -o peer.$out --filter lanczos3 --compression $comp -d half")
  $M -q in4096.exr -o ours.$out $opts --report rep.json --compare peer.$out
  obj="${obj%\}}, \"ours_max_level_rmse\": $(max_rmse rep.json error), \"peer_max_level_rmse\": $(max_rmse rep.json compare_error)}"
  echo "bench: $obj" >&2
  cases+=("$obj")
done
json_list "${cases[@]}"
