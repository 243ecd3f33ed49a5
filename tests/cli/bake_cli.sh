#!/usr/bin/env bash
# bake-noise and bake-marble on real files: every output kind, reports, chaining into mkmip,
# determinism across thread counts, and usage errors (exit 2, listing the choices).
set -euo pipefail
bin=${PARVO_BIN:?}
tmp=${PARVO_TEST_TMP:?}/bake
rm -rf "$tmp" && mkdir -p "$tmp" && cd "$tmp"
fail() { echo "FAIL: $*" >&2; exit 1; }
json() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2], {}, {'d': d}))" "$1" "$2"; }

# Band-limited fBm at 64²: 3 of 8 octaves of 4·2^i cells fit; --no-clamp keeps 8.
"$bin/bake-noise" --pattern fbm --octaves 8 -r 64 -o fbm.png --report fbm.json -q
[ "$(json fbm.json 'd["octaves_used"]')" = 3 ] || fail "64² fbm should use 3 octaves"
[ "$(json fbm.json 'd["octaves_requested"]')" = 8 ] || fail "requested 8"
[ "$(json fbm.json 'd["error_vs_reference"]["max_abs"] < 1e-5')" = True ] || fail "fast path error"
"$bin/bake-noise" --pattern fbm --octaves 8 --no-clamp -r 64 -o fbm_all.png --report all.json -q
[ "$(json all.json 'd["octaves_used"]')" = 8 ] || fail "--no-clamp should keep 8 octaves"
"$bin/bake-noise" --pattern turbulence --octaves auto -r 256 -o auto.png --report auto.json -q
[ "$(json auto.json 'd["octaves_used"]')" = 5 ] || fail "auto at 256² should give 5 octaves"
oiiotool --info fbm.png | grep -q "64 x   64, 1 channel" || fail "fbm.png not a 64² grey image"

# Marble through each built-in UV layout; EXR output is half with linear colours.
for s in plane sphere cylinder revolution; do
  "$bin/bake-marble" --surface $s --profile 0.2,0.4,0.3 -r 96x48 -o "marble_$s.png" -q
  oiiotool --info "marble_$s.png" | grep -q "96 x   48, 3 channel" || fail "marble_$s.png"
done
"$bin/bake-marble" -r 32 -o marble.exr -q
oiiotool --info -v marble.exr | grep -q "half" || fail "EXR should default to half"

# An OBJ mesh with UVs: half the square covered, alpha marks coverage.
cat > tri.obj <<'OBJ'
v 0 0 0
v 1 0 0
v 1 1 0
vt 0 0
vt 1 0
vt 1 1
f 1/1 2/2 3/3
OBJ
"$bin/bake-noise" --pattern wood --ramp wood --mesh tri.obj --padding 1 -r 64 -o tri.png --report tri.json -q
oiiotool --info tri.png | grep -q "4 channel" || fail "mesh bake should have RGBA"
python3 -c "import json,sys; c=json.load(open('tri.json'))['coverage']; sys.exit(0 if 0.5 < c < 0.6 else 1)" \
  || fail "mesh coverage should be about half"

# Volumes: OpenVDB (read back by OpenImageIO) and a slice stack.
"$bin/bake-noise" --pattern turbulence -r 16x12x8 -o vol.vdb --report vol.json -q
oiiotool --info -v vol.vdb | grep -q "full/display size: 16 x 12 x 8" || fail "vdb size"
"$bin/bake-marble" -r 16x12x8 -o vol_marble.vdb -q
oiiotool --info vol_marble.vdb | grep -q "3 channel" || fail "marble vdb has RGB"
"$bin/bake-noise" --pattern turbulence -r 16x12x8 -o "slice_%02d.png" -q
[ "$(ls slice_*.png | wc -l)" = 8 ] || fail "8 slices expected"
oiiotool --info slice_07.png | grep -q "16 x   12" || fail "slice size"

# Chained: the baked texture becomes a MIP pyramid.
"$bin/bake-marble" --tileable -r 128 -o tile.png -q
"$bin/mkmip" tile.png --wrap periodic -o tile.tx -q
oiiotool --info -v tile.tx | grep -q "MIP-map levels: 128x128 64x64" || fail "mkmip of a bake"

# Standard output, and the same bytes for any thread count.
"$bin/bake-noise" --pattern marble -r 80x60 -o - --format png > stdout.png
oiiotool --info stdout.png | grep -q "80 x   60" || fail "stdout png"
"$bin/bake-marble" -r 200x100 -j1 -o j1.png -q
"$bin/bake-marble" -r 200x100 -j2 -o j2.png -q
cmp -s j1.png j2.png || fail "thread count changed the output"

# Usage errors exit 2 and list the choices; runtime errors exit 1 and name the file.
expect() {  # expect CODE PATTERN CMD...
  local code=$1 pat=$2 rc=0 out
  shift 2
  out=$("$@" 2>&1) || rc=$?
  [ "$rc" = "$code" ] || fail "exit $rc (wanted $code): $*"
  echo "$out" | grep -q -- "$pat" || fail "message lacks '$pat': $out"
}
expect 2 "noise, turbulence, fbm, marble, wood" "$bin/bake-noise" --pattern foo -o x.png
expect 2 "trilinear, triquadratic, tricubic, gradient" "$bin/bake-marble" --noise perlin -o x.png
expect 2 "linear, catmull-rom, bspline" "$bin/bake-marble" --ramp-interp cubic -o x.png
expect 2 "plane, sphere, cylinder, revolution, mesh" "$bin/bake-noise" --surface torus -o x.png
expect 2 "marble, wood, grey, fire" "$bin/bake-noise" --ramp pink -o x.png
expect 2 "auto" "$bin/bake-noise" --octaves many -o x.png
expect 2 "resolution" "$bin/bake-noise" -r 0x5 -o x.png
expect 2 "wood cannot tile" "$bin/bake-noise" --pattern wood --tileable -o x.png
expect 2 "volume" "$bin/bake-noise" -r 8x8x8 -o x.png
expect 2 "WxHxD" "$bin/bake-noise" -r 8 -o x.vdb
expect 2 "needs --mesh" "$bin/bake-noise" --surface mesh -o x.png
expect 2 "not a finite number" "$bin/bake-noise" --origin 0,nan,0 -o x.png
expect 2 "automatic octaves" "$bin/bake-noise" --octaves auto --no-clamp -o x.png
expect 1 "missing.obj" "$bin/bake-noise" --mesh missing.obj -o x.png
expect 1 "nodir" "$bin/bake-noise" -o nodir/x.png
[ ! -e x.png ] || fail "a failed run left its output"
ls -a | grep -q "parvo-tmp" && fail "temporary files left behind"
"$bin/bake-noise" --help >help.txt 2>&1 && grep -q -- "--pattern" help.txt || fail "--help"  # a file: grep -q would close a pipe early (SIGPIPE)
"$bin/bake-marble" --version | grep -q "parvo" || fail "--version"
# The README's pictures in data/ are made by scripts/demo.d/60-solid.sh: the same bits today.
src=${PARVO_SOURCE_DIR:?}
"$bin/bake-noise" --pattern turbulence --octaves 3 -r 192 -o turbulence_3.png -q
oiiotool --fail 0 --failpercent 0 --diff "$src/data/turbulence_3.png" turbulence_3.png >/dev/null \
  || fail "data/turbulence_3.png differs from a fresh bake"
echo "bake_cli: ok"
