# mkmip on every image in data/: tiled .tx pyramids with Lanczos-3, a RIP map and the Williams
# layout of the first, and a per-level error report for each (out/mkmip/).
set -euo pipefail
out=$PARVO_OUT/mkmip
mkdir -p "$out"
shopt -s nullglob
inputs=("$PARVO_DATA"/*.png "$PARVO_DATA"/*.exr)
if [ ${#inputs[@]} -eq 0 ]; then echo "demo: data/ holds no images" >&2; exit 1; fi
{
  echo "| input | levels | build s | max level RMSE vs double reference | cascade drift (max) |"
  echo "|---|---|---|---|---|"
} >"$out/summary.md"
for f in "${inputs[@]}"; do
  name=$(basename "${f%.*}")
  "$PARVO_BIN/mkmip" -q "$f" -o "$out/$name.tx" -f lanczos3 --report "$out/$name.json"
  python3 - "$out/$name.json" "$name" >>"$out/summary.md" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
lv = d["levels"]
err = max(l["error"]["rmse"] for l in lv)
# The report holds the other construction's error: cascade_error beside a direct build.
other = [l.get("cascade_error") or l["direct_error"] for l in lv]
drift = max(abs(l["error"]["rmse"] - o["rmse"]) for l, o in zip(lv, other))
print(f"| {sys.argv[2]} | {len(lv)} | {d['seconds']['build']:.3f} | {err:.2e} | {drift:.2e} |")
PY
done
first=${inputs[0]}
"$PARVO_BIN/mkmip" -q "$first" -o "$out/rip.exr" --layout rip
"$PARVO_BIN/mkmip" -q "$first" -o "$out/williams.png" --layout williams -d uint8
cat "$out/summary.md" >&2
