# texbuild --rules on an asset library: data/rules.json maps files to tools by name, the first
# match wins, UDIM sets are one job, unmatched files are listed as skipped; the graph builds
# with ninja -C from anywhere, has nothing to do afterwards, and regenerates when a file comes.
. "$(dirname "$0")/../lib/common.sh"
command -v ninja >/dev/null || { echo "SKIPPED: ninja not installed (scripts/bootstrap installs ninja-build)"; exit 77; }
rules=$PARVO_SOURCE_DIR/data/rules.json
mkdir -p "$T/lib/wall" "$T/lib/.cache"
oiiotool --pattern noise 64x48 3 -d uint8 -o "$T/lib/wall/brick_albedo.png"
oiiotool --pattern noise 32x32 1 -d uint16 -o "$T/lib/wall/brick_height.tif"
oiiotool --pattern noise 32x32 3 -d uint8 -o "$T/lib/wall/brick_rough.png"
for t in 1001 1002; do oiiotool --pattern noise 32x32 3 -d uint8 -o "$T/lib/set_albedo.$t.png"; done
echo notes >"$T/lib/notes.txt"
cp "$T/lib/wall/brick_albedo.png" "$T/lib/.cache/old_albedo.png"

expect_status 0 texbuild --rules "$rules" "$T/lib" -o "$T/b/build.ninja" --report "$T/r.json"
expect_stderr "warning: $T/lib/notes.txt: no rule matches it"
expect_stderr "4 jobs, 1 files skipped"
python3 - "$T/r.json" <<'PY' && ok || fail "texbuild --rules report"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["jobs"] == 4 and r["skipped"] == [r["skipped"][0]] and r["skipped"][0].endswith("notes.txt"), r
sets = [j for j in r["library"] if len(j["inputs"]) == 2]
assert len(sets) == 1 and sets[0]["outputs"][1].endswith("assets/set_albedo.1002.tx"), r["library"]
PY
grep -q -- "--bumpslopes" "$T/b/build.ninja" && ok || fail "the height rule's options are not in the graph"
grep -q -- "brick_rough.png -o $T/b/assets/wall/brick_rough.tx --colorspace raw" "$T/b/build.ninja" && ok ||
  fail "the roughness rule: $(grep rough "$T/b/build.ninja" | head -2)"
(cd / && ninja -C "$T/b" >"$T/n1.log" 2>&1) && ok || fail "ninja: $(tail -5 "$T/n1.log")"
for f in wall/brick_albedo.tx wall/brick_height.bump.tx wall/brick_rough.tx set_albedo.1001.tx set_albedo.1002.tx; do
  expect_file "$T/b/assets/$f"
done
(cd / && ninja -C "$T/b" 2>&1 | grep -q "no work to do") && ok || fail "a second ninja run did work"
# A new file in the folder: the graph regenerates and builds just it.
sleep 1; oiiotool --pattern noise 16x16 3 -d uint8 -o "$T/lib/new_albedo.png"
(cd / && ninja -C "$T/b" >"$T/n2.log" 2>&1) && ok || fail "ninja after a new file: $(tail -5 "$T/n2.log")"
grep -q "mkmip new_albedo.tx" "$T/n2.log" && ! grep -q "brick_albedo" "$T/n2.log" && ok || fail "rebuilt: $(cat "$T/n2.log")"
# make builds the same graph.
expect_status 0 texbuild --rules "$rules" "$T/lib" -o "$T/m/Makefile" --format make
(cd / && make -s -C "$T/m" >"$T/m.log" 2>&1) && ok || fail "make: $(tail -5 "$T/m.log")"
expect_file "$T/m/assets/set_albedo.1002.tx"
# Scene builds use the same rules: the texture's mkmip job gets what the plan does not set.
cat >"$T/scene.json" <<J
{"camera": {"resolution": [32, 24], "fov": 60}, "sampling": {"method": "trilinear"},
 "objects": [{"shape": "plane", "angle": 0, "distance": 2, "tiles": 1,
              "material": {"texture": {"file": "lib/wall/brick_albedo.png", "wrap": "periodic"}}}]}
J
cat >"$T/tile_rules.json" <<J
{"rules": [{"match": "*_albedo.*", "tool": "mkmip", "options": ["--tile", "32", "--wrap", "black"]}]}
J
expect_status 0 texbuild "$T/scene.json" --rules "$T/tile_rules.json" -o "$T/s/build.ninja"
grep -q -- "--wrap periodic.*--tile 32" "$T/s/build.ninja" && ! grep -q -- "--wrap black" "$T/s/build.ninja" && ok ||
  fail "scene + rules: $(grep mkmip "$T/s/build.ninja" | head -1)"
grep -q -- "--rules $T/tile_rules.json" "$T/s/build.ninja" && ok || fail "the regenerate rule drops --rules"
# Usage errors.
expect_status 2 texbuild "$T/lib" -o "$T/x.ninja"
expect_stderr "need --rules"
expect_status 1 texbuild --rules "$T/scene.json" "$T/lib" -o "$T/x.ninja"
expect_stderr "a rules file is"
finish
