#!/usr/bin/env bash
# The brick plane receding to the horizon, rendered with every sampling method and measured
# against the supersampled reference: images, side-by-side figure, report, tables, plot.
set -euo pipefail
out=$PARVO_OUT/texrender
mkdir -p "$out"
"$PARVO_BIN/texrender" --role replace \
  --compare nearest,bilinear,mip-nearest,trilinear,ripmap,aniso,ewa,sat,sat-tent \
  --each "$out/plane_" --save-reference "$out/plane_reference.png" \
  --report "$out/report.json" --markdown "$out/report.md" --csv "$out/report.csv" --plot "$out/error_vs_time.svg" \
  -o "$out/plane_all_methods.png"
# The lecture's figure: no filtering / MIP mapping / summed-area table / EWA.
"$PARVO_BIN/texrender" --role replace --compare nearest,trilinear,sat,ewa --size 320x240 --sweep-frames 0 \
  --strata 8 --repeat 1 -o "$out/figure.png"
# The level-selection formulas compared: trilinear with each, error and popping in the reports.
for f in euclidean max footprint; do
  "$PARVO_BIN/texrender" --role replace --compare trilinear --lod-formula "$f" --report "$out/lod_$f.json" \
    -o "$out/lod_$f.png"
done
# A lit sphere: the texture as Phong kd.
"$PARVO_BIN/texrender" --scene sphere --angle 30 --tiles 6 --method ewa -o "$out/sphere_ewa.png"
cat "$out/report.md"
