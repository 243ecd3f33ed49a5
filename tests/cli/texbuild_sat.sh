# Summed-area tables through an asset build: texbuild adds `mksat --texture` only where the
# scene's method reads a table, the built scene names the table, texrender reads it, and the
# image is the one texrender gives when it builds the table itself (order 1: bit for bit;
# order 2: both exact fixed point with different units, within 1e-6).
. "$(dirname "$0")/../lib/common.sh"
command -v ninja >/dev/null || { echo "SKIPPED: ninja not installed (scripts/bootstrap installs ninja-build)"; exit 77; }
json() { python3 -c "import json,sys; j=json.load(open('$1')); print($2)"; }

expect_status 0 texrender --write-bricks --brick-size 128 -o "$T/bricks.png"
scene() {  # method, output
  cat >"$2" <<J
{"camera": {"resolution": [64, 48], "fov": 60}, "sampling": {"method": "$1"},
 "objects": [{"shape": "plane", "angle": 70, "distance": 3, "tiles": 1,
              "material": {"texture": {"file": "$T/bricks.png", "wrap": "periodic"}}}]}
J
}
for m in sat sat-tent; do
  scene $m "$T/$m.json"
  expect_status 0 texneeds "$T/$m.json" --report "$T/$m.needs.json"
  [ "$(json "$T/$m.needs.json" "j['textures'][0]['sat_read']")" = True ] && ok || fail "$m: texneeds says no table is read"
  mkdir -p "$T/$m"
  expect_status 0 texbuild "$T/$m.json" -o "$T/$m/build.ninja"
  order=1; [ $m = sat-tent ] && order=2
  grep -q "mksat .*--texture --order $order" "$T/$m/build.ninja" && ok || fail "$m: no mksat job in the graph"
  (cd "$T/$m" && ninja >"$T/$m.ninja.log" 2>&1) && ok || fail "$m: ninja failed: $(tail -5 "$T/$m.ninja.log")"
  built=$T/$m/assets/$m.built.json
  table=$(json "$built" "j['objects'][0]['material']['texture']['sat']")
  expect_file "$table"
  expect_status 0 texrender --scene "$built" -o "$T/$m.file.exr"
  expect_status 0 texrender --scene "$T/$m.json" -o "$T/$m.own.exr"
  tol=0; [ $m = sat-tent ] && tol=1e-6
  idiff -fail $tol -a "$T/$m.file.exr" "$T/$m.own.exr" >"$T/$m.idiff" 2>&1 && ok || fail "$m: images differ: $(cat "$T/$m.idiff")"
  # Single-texture mode reads the same table.
  expect_status 0 texrender "$T/bricks.png" --sat "$table" --wrap periodic --method $m --size 48x32 -o "$T/$m.cli.exr"
  expect_status 0 texrender "$T/bricks.png" --wrap periodic --method $m --size 48x32 -o "$T/$m.cli-own.exr"
  idiff -fail $tol -a "$T/$m.cli.exr" "$T/$m.cli-own.exr" >/dev/null 2>&1 && ok || fail "$m: --sat render differs"
done

# Where no table is read, none is built.
scene trilinear "$T/tri.json"
expect_status 0 texbuild "$T/tri.json" -o "$T/tri/build.ninja"
grep -q mksat "$T/tri/build.ninja" && fail "trilinear scene gets a mksat job" || ok

# Tables that cannot serve: stored values, an order-1 table for tents, another texture's size.
expect_status 0 mksat "$T/bricks.png" -o "$T/stored.exr"
expect_status 1 texrender "$T/bricks.png" --sat "$T/stored.exr" --method sat --size 8x8 -o "$T/x.exr"
expect_stderr "stored.exr: the table sums stored values, not texture values .make it with mksat --texture."
expect_no_file "$T/x.exr"
expect_status 2 texrender "$T/bricks.png" --sat "$T/sat/assets/objects0_material_texture.sat.exr" --method sat-tent \
  --size 8x8 -o "$T/x.exr"
expect_stderr "order 2"
expect_status 0 texrender --write-bricks --brick-size 64 -o "$T/small.png"
expect_status 1 texrender "$T/small.png" --sat "$T/sat/assets/objects0_material_texture.sat.exr" --method sat \
  --size 8x8 -o "$T/x.exr"
expect_stderr "128x128 texels, the texture has 64x64"
expect_status 2 mksat "$T/bricks.png" --colorspace raw -o "$T/y.exr"
expect_stderr "--texture"
expect_no_file "$T/y.exr"

finish
