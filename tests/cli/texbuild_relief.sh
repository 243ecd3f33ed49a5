# Relief in asset builds: heights -> mknormal -> mkmip --normal-map chained by ninja, an unlit
# normal map left out, a no-op rebuild, a changed height file rebuilding only its own chain,
# and the economized assets rendering the same image as the full ones.
. "$(dirname "$0")/../lib/common.sh"
command -v ninja >/dev/null || { echo "SKIPPED: ninja not installed (scripts/bootstrap installs ninja-build)"; exit 77; }
json() { python3 -c "import json,sys; j=json.load(open('$1')); print($2)"; }

expect_status 0 texrender --write-bricks --brick-size 64 -o "$T/bricks.png"
expect_status 0 bake-noise --pattern fbm --tileable -r 128 --octaves 4 -d uint16 -o "$T/h1.png"
expect_status 0 bake-noise --pattern fbm --tileable -r 128 --octaves 4 --seed 3 -d uint16 -o "$T/h2.png"
# A lit, normal-mapped sphere far enough away to drop fine levels; a label sphere (role
# replace) whose normal map changes nothing; a bump-mapped sphere.
cat >"$T/scene.json" <<J
{"camera": {"resolution": [96, 48], "fov": 40},
 "lights": [{"position": [-4, 6, -2], "intensity": [1, 1, 1]}],
 "objects": [
   {"shape": "sphere", "distance": 0, "tiles": 1, "segments": 32, "transform": {"translate": [-1.2, 0, 6], "scale": 0.5},
    "material": {"ks": 0.5, "texture": {"file": "bricks.png"}, "normal_map": {"heights": "h1.png", "strength": 4}}},
   {"shape": "sphere", "distance": 0, "tiles": 1, "segments": 32, "transform": {"translate": [0, 0, 6], "scale": 0.5},
    "material": {"role": "replace", "texture": {"file": "bricks.png"}, "normal_map": {"heights": "h2.png"}}},
   {"shape": "sphere", "distance": 0, "tiles": 1, "segments": 32, "transform": {"translate": [1.2, 0, 6], "scale": 0.5},
    "material": {"texture": {"file": "bricks.png"}, "bump": {"file": "h2.png", "scale": 0.05}}}]}
J

expect_status 0 texneeds "$T/scene.json" --report "$T/needs.json"
grep -q "does not matter" "$T/stdout" && ok || fail "texneeds summary: $(cat "$T/stdout")"
[ "$(json "$T/needs.json" "[t.get('matters') for t in j['textures'] if t['slot'] in ('normal_map', 'bump')]")" = "[True, False, True]" ] && ok ||
  fail "matters: $(json "$T/needs.json" "[(t['key'], t.get('matters')) for t in j['textures']]")"
[ "$(json "$T/needs.json" "j['textures'][1]['finest'] > 0")" = True ] && ok || fail "normal map finest: $(json "$T/needs.json" "j['textures'][1]")"

mkdir -p "$T/econ" "$T/full"
expect_status 0 texbuild "$T/scene.json" -o "$T/econ/build.ninja"
(cd "$T/econ" && ninja -j2 >"$T/ninja1.log" 2>&1) && ok || fail "ninja failed: $(tail -5 "$T/ninja1.log")"
[ "$(grep -c mknormal "$T/ninja1.log")" = 1 ] && ok || fail "want one mknormal run (the lit map): $(cat "$T/ninja1.log")"
built=$T/econ/assets/scene.built.json
[ "$(json "$built" "'normal_map' in j['objects'][1]['material'], j['objects'][0]['material']['normal_map']['roughness']")" = "False length" ] && ok ||
  fail "built scene: $(cat "$built")"
(cd "$T/econ" && ninja -n) 2>&1 | grep -q "no work to do" && ok || fail "second ninja has work"

# A changed height file reruns its chain (mknormal, then mkmip) and nothing else.
touch "$T/h1.png"  # now: newer than the outputs (ninja compares nanosecond mtimes)
(cd "$T/econ" && ninja >"$T/ninja2.log" 2>&1) && ok || fail "ninja after touch failed"
[ "$(grep -c 'mknormal\|mkmip' "$T/ninja2.log")" = 2 ] && grep -q "normalmap.tif" "$T/ninja2.log" && ok ||
  fail "touch rebuilt: $(cat "$T/ninja2.log")"
(cd "$T/econ" && ninja -n) 2>&1 | grep -q "no work to do" && ok || fail "not up to date after the rebuild"

# Full assets: every level, every map (the unlit one too); both render the same image.
expect_status 0 texbuild "$T/scene.json" --full -o "$T/full/build.ninja"
(cd "$T/full" && ninja -j2 >"$T/ninja3.log" 2>&1) && ok || fail "full ninja failed: $(tail -5 "$T/ninja3.log")"
[ "$(grep -c mknormal "$T/ninja3.log")" = 2 ] && ok || fail "full build: $(cat "$T/ninja3.log")"
econ_levels=$(mip_sizes "$T/econ/assets/objects0_material_normalmap.tif" | wc -w)
full_levels=$(mip_sizes "$T/full/assets/objects0_material_normalmap.tif" | wc -w)
[ "$econ_levels" -lt "$full_levels" ] && ok || fail "normal map levels econ $econ_levels, full $full_levels"
expect_status 0 texrender --scene "$built" -o "$T/econ.exr"
expect_status 0 texrender --scene "$T/full/assets/scene.full.built.json" -o "$T/full.exr"
idiff -fail 1e-6 "$T/econ.exr" "$T/full.exr" >"$T/idiff.log" 2>&1 && ok || fail "images differ: $(tail -4 "$T/idiff.log")"

# The Makefile form builds the same chain and is then up to date.
expect_status 0 texbuild "$T/scene.json" --format make -o "$T/make/Makefile"
(cd "$T/make" && make -s -j2 >/dev/null 2>&1 && make -q) && ok || fail "make build or make -q failed"
expect_file "$T/make/assets/objects0_material_normalmap.normal.png"

# Bad relief entries name the key path.
sed 's/"strength": 4/"strength": "x"/' "$T/scene.json" >"$T/bad.json"
expect_status 1 texbuild "$T/bad.json" -o "$T/bad.ninja"
expect_stderr 'objects\[0\].material.normal_map.strength: expected a number'
finish
