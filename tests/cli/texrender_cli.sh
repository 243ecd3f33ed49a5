# texrender on real files: the built-in bricks, maketx and mkmip pyramids, the comparison
# outputs, the options' errors.
set -u
: "${PARVO_BIN:?PARVO_BIN must point at the staged bin/}"
T=${PARVO_TEST_TMP:-$(mktemp -d)}
rm -rf "$T" && mkdir -p "$T"
export PATH="$PARVO_BIN:$PATH"
fails=0 checks=0
ok() { checks=$((checks + 1)); }
fail() { echo "FAIL: $*" >&2; fails=$((fails + 1)); checks=$((checks + 1)); }
run() {  # run STATUS CMD...: the exit status must be STATUS; stderr kept in $T/stderr
  local want=$1; shift
  "$@" >"$T/stdout" 2>"$T/stderr"
  local got=$?
  [ "$got" = "$want" ] && ok || fail "exit $got (want $want): $* :: $(head -c 300 "$T/stderr")"
}
size_of() { oiiotool --info "$1" | sed -E 's/^[^:]*: *([0-9]+) x +([0-9]+).*/\1x\2/'; }
json() { python3 -c "import json,sys; j=json.load(open('$1')); print($2)"; }

# The built-in bricks (each tool start costs about a second: few runs, many checks each).
run 0 texrender --method ewa --size 64x48 -o "$T/plane_ewa.png"
[ "$(size_of "$T/plane_ewa.png")" = "64x48" ] && ok || fail "wrong size"
run 0 texrender --scene cylinder --size 40x30 --role diffuse --light 1,2,-3@0.8,0.8,1 --ks-map "$T/plane_ewa.png" \
  --shininess-map "$T/plane_ewa.png" -o "$T/cylinder.exr"
[ "$(size_of "$T/cylinder.exr")" = "40x30" ] && ok || fail "cylinder: wrong size"
run 0 texrender --angle 89.99 --size 32x24 --method ewa -o "$T/sliver.exr"  # nearly edge-on
[ "$(oiiotool --stats "$T/sliver.exr" | awk '/NanCount/ {print $3 + $4 + $5}')" = 0 ] && ok || fail "NaN in the sliver"

# Pyramid files made by maketx and by mkmip.
oiiotool --pattern checker:width=4:height=4 64x64 3 -d half -o "$T/check.exr"
maketx "$T/check.exr" -o "$T/check.tx.exr" --wrap periodic >/dev/null 2>&1 && ok || fail "maketx failed"
run 0 texrender "$T/check.tx.exr" --size 48x32 --method trilinear -o "$T/tx.png"
if command -v mkmip >/dev/null; then
  run 0 mkmip "$T/check.exr" -o "$T/rip.exr" --layout rip --wrap periodic -d float
  run 0 texrender "$T/rip.exr" --size 48x32 --method ripmap -o "$T/rip.png"
  run 0 mkmip "$T/check.exr" -o "$T/will.exr" --layout williams
  run 0 texrender "$T/will.exr" --size 48x32 --method aniso -o "$T/will.png"
fi
run 0 texrender "$T/check.exr" --size 48x32 --method ripmap --wrap mirror -o "$T/plain.png"  # pyramid built in memory

# The comparison (every method, on the sphere): report, tables, plot, side by side.
all=nearest,bilinear,mip-nearest,trilinear,ripmap,aniso,ewa
run 0 texrender --scene sphere --tiles 8 --role replace --compare "$all" --size 48x32 --strata 4 --sweep-frames 3 --sweep-strata 2 \
  --repeat 1 --report "$T/r.json" --markdown "$T/r.md" --csv "$T/r.csv" --plot "$T/r.svg" \
  --each "$T/each_" --save-reference "$T/ref.exr" -o "$T/side.png"
[ "$(size_of "$T/side.png")" = "360x32" ] && ok || fail "side by side: $(size_of "$T/side.png")"
[ "$(json "$T/r.json" "len(j['methods'])")" = 7 ] && ok || fail "report lacks methods"
for k in render_s lookups_per_s rmse psnr_db max_abs popping flicker; do
  json "$T/r.json" "j['methods'][0]['$k']" >/dev/null 2>&1 && ok || fail "report lacks $k"
done
json "$T/r.json" "j['reference']['converged'] in (True, False)" | grep -q True && ok || fail "report lacks convergence"
[ "$(json "$T/r.json" "int(j['methods'][0]['rmse'] > j['methods'][6]['rmse'])")" = 1 ] && ok || fail "ewa not better than nearest"
grep -q '| ewa |' "$T/r.md" && ok || fail "markdown table"
[ "$(wc -l <"$T/r.csv")" = 8 ] && ok || fail "csv rows"
grep -q '<svg' "$T/r.svg" && ok || fail "svg"
for m in nearest bilinear mip-nearest trilinear ripmap aniso ewa; do [ -s "$T/each_$m.png" ] && ok || fail "each_$m.png"; done
cmp -s "$T/each_nearest.png" "$T/each_ewa.png" && fail "nearest and ewa gave the same image" || ok
[ -s "$T/ref.exr" ] && ok || fail "reference image"
run 0 texrender --reference --strata 2 --size 32x24 -o "$T/ref_only.png"
run 0 texrender --method trilinear --size 32x24 --strata 2 --sweep-frames 0 --report "$T/one.json" -o "$T/one.png"
[ "$(json "$T/one.json" "len(j['methods'])")" = 1 ] && ok || fail "single-method report"
texrender --size 16x16 -o - >"$T/stdout.exr" 2>"$T/stderr" && ok || fail "stdout: $(cat "$T/stderr")"
[ "$(head -c 4 "$T/stdout.exr" | od -An -tx1 | tr -d ' ')" = 762f3101 ] && ok || fail "stdout is not EXR"

# Errors: runtime 1 naming the file, usage 2 listing choices; no output left behind.
run 1 texrender "$T/missing.exr" -o "$T/x.png"
grep -q "missing.exr" "$T/stderr" && ok || fail "error does not name the file"
[ -e "$T/x.png" ] && fail "output left after an error" || ok
run 2 texrender --method sharpest -o "$T/x.png"
grep -q "ewa" "$T/stderr" && ok || fail "usage error does not list the methods"
for bad in "--compare trilinear,bogus" "--size 0x10" "--angle nan" "--light 1,2" "--max-aniso 0"; do
  run 2 texrender $bad -o "$T/x.png"
done
run 2 texrender "$T/check.exr" -o "$T/check.exr"
run 0 texrender --help
grep -q "mip-nearest" "$T/stdout" && ok || fail "--help lacks the methods"
run 0 texrender --version

echo "texrender_cli: $checks checks, $fails failed"
[ "$fails" = 0 ]
