# texneeds and texbuild on a small scene: the graph builds, is up to date afterwards, rebuilds
# when the scene changes, and the economized assets render the same image as the full ones.
. "$(dirname "$0")/../lib/common.sh"
command -v ninja >/dev/null || { echo "SKIPPED: ninja not installed (scripts/bootstrap installs ninja-build)"; exit 77; }
json() { python3 -c "import json,sys; j=json.load(open('$1')); print($2)"; }

expect_status 0 texrender --write-bricks --brick-size 64 -o "$T/bricks.png"
# A 64² wall 1/8 texel per pixel away (λ ≈ 3.1), and a small marble-baked sphere.
cat >"$T/scene.json" <<J
{"camera": {"resolution": [64, 48], "fov": 60},
 "sampling": {"method": "trilinear"},
 "objects": [
   {"shape": "plane", "angle": 0, "distance": 5.7, "tiles": 1,
    "material": {"texture": {"file": "bricks.png", "wrap": "periodic"}}},
   {"shape": "sphere", "distance": 0, "tiles": 2, "segments": 24, "transform": {"translate": [0.6, 0, 4], "scale": 0.3},
    "material": {"texture": {"wrap": "periodic,clamp", "bake": {"pattern": "marble", "radius": 1, "resolution": 256}}}}]}
J

expect_status 0 texneeds "$T/scene.json" --report "$T/needs.json"
grep -q "MIP levels 3..4" "$T/stdout" && ok || fail "texneeds summary: $(cat "$T/stdout")"
[ "$(json "$T/needs.json" "j['textures'][0]['finest'], j['textures'][0]['coarsest']")" = "3 4" ] && ok ||
  fail "needs levels: $(json "$T/needs.json" "j['textures'][0]")"
r=$(json "$T/needs.json" "j['textures'][1]['bake']['resolution'] < 256 and j['textures'][1]['bake']['octaves'] < j['textures'][1]['bake']['full_octaves']")
[ "$r" = True ] && ok || fail "bake not reduced: $(json "$T/needs.json" "j['textures'][1]['bake']")"

# The economized graph: builds, then nothing to do.
mkdir -p "$T/econ" "$T/full"
expect_status 0 texbuild "$T/scene.json" -o "$T/econ/build.ninja"
(cd "$T/econ" && ninja >"$T/ninja1.log" 2>&1) && ok || fail "ninja failed: $(tail -5 "$T/ninja1.log")"
grep -q "bake-noise" "$T/ninja1.log" && grep -q "mkmip" "$T/ninja1.log" && ok || fail "ninja did not run the tools"
# A relative scene path, built from another folder: the graph works from its own (ninja -C).
mkdir -p "$T/rel" "$T/tree"
(cd "$T" && texbuild -q scene.json -o rel/build.ninja) && ok || fail "texbuild with a relative scene path"
(cd / && ninja -C "$T/rel" >"$T/ninja_rel.log" 2>&1) && ok || fail "ninja -C from /: $(tail -3 "$T/ninja_rel.log")"
# texbuild run from the build tree finds the tools beside its own folder (apps/TOOL/TOOL).
tree=$PARVO_TEST_BIN/../../apps
if [ -x "$tree/texbuild/texbuild" ]; then
  "$tree/texbuild/texbuild" -q "$T/scene.json" -o "$T/tree/build.ninja" && ok || fail "build-tree texbuild"
  grep -q "apps/mkmip/mkmip" "$T/tree/build.ninja" && ok || fail "build-tree graph names no apps/mkmip/mkmip"
  (cd / && ninja -C "$T/tree" >"$T/ninja_tree.log" 2>&1) && ok || fail "build-tree graph: $(tail -3 "$T/ninja_tree.log")"
fi
(cd "$T/econ" && ninja -n) >"$T/ninja2.log" 2>&1
grep -q "no work to do" "$T/ninja2.log" && ok || fail "second ninja -n has work: $(cat "$T/ninja2.log")"
[ "$(mip_sizes "$T/econ/assets/objects0_material_texture.tif")" = "8x8 4x4" ] && ok ||
  fail "economized levels: $(mip_sizes "$T/econ/assets/objects0_material_texture.tif")"

# Touching the scene regenerates the graph and reruns the jobs. Everything else is moved a
# minute into the past rather than the scene into the future: a future mtime stays newer than
# the regenerated build.ninja and ninja loops on its manifest.
find "$T" -type f -exec touch -d "-1 minute" {} +
touch "$T/scene.json"
(cd "$T/econ" && ninja) >"$T/ninja3.log" 2>&1 && ok || fail "ninja after touch failed: $(tail -5 "$T/ninja3.log")"
grep -q "texbuild" "$T/ninja3.log" && grep -q "mkmip" "$T/ninja3.log" && ok || fail "touch did not rebuild: $(cat "$T/ninja3.log")"
(cd "$T/econ" && ninja -n) 2>&1 | grep -q "no work to do" && ok || fail "not up to date after the rebuild"

# The full graph, and the same image from both, bit for bit: the wall's levels from level 3 on
# (the file records its place in the chain) and the bake's level of its full-density bake.
expect_status 0 texbuild "$T/scene.json" --full -o "$T/full/build.ninja"
(cd "$T/full" && ninja >/dev/null 2>&1) && ok || fail "full ninja failed"
[ "$(mip_sizes "$T/full/assets/objects0_material_texture.tif" | wc -w)" = 7 ] && ok || fail "full pyramid is not 7 levels"
expect_status 0 texrender --scene "$T/econ/assets/scene.built.json" -o "$T/econ.exr"
expect_status 0 texrender --scene "$T/full/assets/scene.full.built.json" -o "$T/full.exr"
idiff -fail 0 "$T/econ.exr" "$T/full.exr" >"$T/idiff.log" 2>&1 && ok || fail "economized image differs: $(tail -3 "$T/idiff.log")"
# --bakes band-limited: the 16² bake has no octaves left (the ramp of the mean, not the mean of
# the ramp), so the sphere's pixels change, within RMS 0.03; the wall stays the same.
mkdir -p "$T/band"
expect_status 0 texbuild "$T/scene.json" --bakes band-limited -o "$T/band/build.ninja"
(cd "$T/band" && ninja >/dev/null 2>&1) && ok || fail "band-limited ninja failed"
grep -q -- "--box-level" "$T/econ/build.ninja" && ! grep -q -- "--box-level" "$T/band/build.ninja" && ok ||
  fail "exact and band-limited graphs: $(grep -o 'bake-noise.*' "$T/band/build.ninja" | head -1)"
expect_status 0 texrender --scene "$T/band/assets/scene.built.json" -o "$T/band.exr"
rms=$(idiff "$T/band.exr" "$T/full.exr" 2>&1 | awk '/RMS error/ {print $4}')
python3 -c "import sys; sys.exit(0 if 0 < float('$rms') < 0.03 else 1)" && ok || fail "band-limited image RMS $rms not in (0, 0.03)"
oiiotool "$T/band.exr" --cut 27x48+0+0 -o "$T/band_wall.exr" && oiiotool "$T/full.exr" --cut 27x48+0+0 -o "$T/full_wall.exr"
idiff -fail 0 "$T/band_wall.exr" "$T/full_wall.exr" >"$T/idiff.log" 2>&1 && ok || fail "walls differ: $(tail -3 "$T/idiff.log")"

# make and JSON forms.
expect_status 0 texbuild "$T/scene.json" --format make -o "$T/econ/Makefile" --assets "$T/make-assets"
(cd "$T/econ" && make -s -j2 >/dev/null 2>&1 && make -q) && ok || fail "make build or make -q failed"
expect_status 0 texbuild "$T/scene.json" --format json -o "$T/graph.json"
[ "$(json "$T/graph.json" "len(j['jobs']), j['jobs'][2]['after']")" = "3 [1]" ] && ok ||
  fail "JSON graph: $(head -c 300 "$T/graph.json")"

# Bad scenes: errors name the key path.
sed 's/"distance": 5.7/"distance": "far"/' "$T/scene.json" >"$T/bad.json"
expect_status 1 texneeds "$T/bad.json"
expect_stderr 'bad.json: objects\[0\].distance: expected a number'
expect_status 1 texrender --scene "$T/bad.json" -o "$T/x.png"
expect_stderr 'objects\[0\].distance'
expect_status 2 texrender --scene "$T/scene.json" --method ewa -o "$T/x.png"
expect_stderr 'does not apply with --scene'
# The supersampled reference of a one-object scene; several objects have no single material.
python3 -c "import json; j=json.load(open('$T/scene.json')); j['objects']=j['objects'][:1]; json.dump(j, open('$T/one.json','w'))"
expect_status 0 texrender --scene "$T/one.json" --reference --strata 2 -o "$T/ref.exr"
expect_file "$T/ref.exr"
expect_status 2 texrender --scene "$T/scene.json" --reference -o "$T/ref2.exr"
expect_stderr 'one-object scene'
expect_no_file "$T/ref2.exr"
finish
