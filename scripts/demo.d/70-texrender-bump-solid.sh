#!/usr/bin/env bash
# texrender with relief and solid textures: a bump-mapped sphere (silhouette unchanged), the
# same height field as displacement (silhouette changed), a normal-mapped plane with and
# without the pyramid's roughness, and the marble vase per pixel against its bake.
set -euo pipefail
bin=$PARVO_BIN
out=$PARVO_OUT/texrender-relief
mkdir -p "$out"

# A tileable fBm height field, made here, as 16-bit PNG (raw data).
"$bin/bake-noise" --pattern fbm --octaves 4 --frequency 6 --tileable -r 512 -d uint16 \
  -o "$out/height.png" -q
"$bin/texrender" --scene sphere --angle 30 --tiles 2 --size 384x288 --ks 0.4 --shininess 32 \
  --bump "$out/height.png" --bump-scale 0.25 -o "$out/sphere_bump.png"
"$bin/texrender" --scene sphere --angle 30 --tiles 2 --size 384x288 --ks 0.4 --shininess 32 \
  -o "$out/sphere_plain.png"
"$bin/texrender" --scene sphere --angle 30 --tiles 2 --size 384x288 --ks 0.4 --shininess 32 \
  --displace "$out/height.png" --displace-scale 0.25 --tessellation 512 -o "$out/sphere_displaced.png"

# A normal map and its pyramid with roughness; a receding plane with a grazing highlight.
"$bin/mknormal" "$out/height.png" --wrap periodic --scale 8 -o "$out/normal.png" -q
"$bin/mkmip" --normal-map "$out/normal.png" --wrap periodic -o "$out/normal_mip.exr" -q
for f in none toksvig; do
  "$bin/texrender" --normal-map "$out/normal_mip.exr" --scene plane --angle 70 --tiles 4 \
    --size 320x240 --light 0,30,60 --ka 0 --ks 1 --shininess 64 --specular-filter $f \
    --compare trilinear,ewa --strata 8 --sweep-frames 4 --sweep-step 0.5 --repeat 1 \
    --report "$out/normal_$f.json" --markdown "$out/normal_$f.md" -o "$out/normal_$f.png"
done

# The marble vase: per pixel (band-limited) against the bake with MIP filtering.
vase=(--scene vase --solid marble --distance 5 --angle 20)
"$bin/texrender" "${vase[@]}" --size 320x320 --compare procedural,trilinear,ewa --strata 8 --sweep-frames 4 --repeat 3 \
  --report "$out/vase.json" --markdown "$out/vase.md" -o "$out/vase_compare.png"
"$bin/texrender" "${vase[@]}" --size 384x384 -o "$out/marble_vase.png"
cat "$out/normal_none.md" "$out/normal_toksvig.md" "$out/vase.md"
