#!/usr/bin/env bash
# Texture lookups per second, ours (parvo Sampler) against OIIO's TextureSystem, on the same
# 4096² tiled MIP EXR made by maketx; single-threaded, warm cache; with each method's error
# against the same supersampled reference. Prints a JSON list of case objects.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/lib.sh"
work=${PARVO_BENCH_WORK:-/tmp}/texsys
mkdir -p "$work"
bin=$PARVO_BENCH_BIN/texsys
size=${TEXSYS_SIZE:-4096}
strata=${TEXSYS_STRATA:-16}
if [ ! -s "$work/bricks.tx.exr" ]; then
  "$bin" brick "$work/bricks.exr" "$size"
  maketx "$work/bricks.exr" -o "$work/bricks.tx.exr" --wrap periodic --filter box -d half --tile 64 64 >/dev/null
fi
[ -s "$work/ref.exr" ] || "$bin" reference "$work/bricks.tx.exr" "$work/ref.exr" "$strata" > "$work/ref.json"
"$bin" ours "$work/bricks.tx.exr" "$work/ref.exr" > "$work/ours.json"
"$bin" peer "$work/bricks.tx.exr" "$work/ref.exr" > "$work/peer.json"
python3 - "$work" "$size" <<'PY'
import json, sys
work, size = sys.argv[1], sys.argv[2]
ours = json.load(open(f"{work}/ours.json"))
peer = json.load(open(f"{work}/peer.json"))
ref = json.load(open(f"{work}/ref.json"))
# (our method, TextureSystem mode it is compared with)
pairs = [("nearest", "nearest"), ("bilinear", "bilinear"), ("mip-nearest", "mip-nearest"),
         ("trilinear", "trilinear"), ("aniso", "aniso"), ("ewa", "aniso")]
cases = []
for m, p in pairs:
    o, q = ours["methods"][m], peer["methods"][p]
    cases.append({
        "case": f"texsys {m} vs TextureSystem {p}, {size}^2 tiled half EXR, {o['lookups']} lookups, 1 thread CPU time",
        "ours_s": o["seconds"], "peer": "oiio-texturesystem", "peer_s": q["seconds"],
        "ratio": q["seconds"] / o["seconds"],
        "ours_peak_mib": ours["peak_mib"], "peer_peak_mib": peer["peak_mib"],
        "ours_lookups_per_s": o["lookups_per_s"], "peer_lookups_per_s": q["lookups_per_s"],
        "ours_rmse": o["rmse"], "peer_rmse": q["rmse"], "ours_max_abs": o["max_abs"], "peer_max_abs": q["max_abs"],
        "reference_spp": ref["samples_per_pixel"],
        "reference_change_rmse": ref["change_when_samples_doubled_rmse"]})
print(json.dumps(cases, indent=2))
PY
