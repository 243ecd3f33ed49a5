# Non-finite input, per image-reading tool: an error by default (one line, the count and the
# first position, no output) whose hint names only options the tool has; --fixnan black|box3
# repairs it (black: 0, box3: the mean of the finite neighbours).
. "$(dirname "$0")/../lib/common.sh"
command -v oiiotool >/dev/null || { echo "SKIPPED: oiiotool (openimageio-tools) makes the inputs"; exit 77; }
cd "$T" || exit 1
oiiotool --pattern constant:color=0.5,0.5,0.5 8x8 3 -d float --fill:color=nan,nan,nan 1x1+3+2 -o nan.exr
oiiotool --pattern constant:color=0.5 8x8 1 -d float --fill:color=inf 1x1+5+1 -o heights.exr
[ "$(nonfinite_count nan.exr)" = 3 ] && [ "$(nonfinite_count heights.exr)" = 1 ] && ok || fail "inputs not made"
printf '{"camera": {"resolution": [16, 12]},
 "objects": [{"shape": "plane", "material": {"texture": "nan.exr"}}]}\n' >scene.json

# refused TOOL INPUT COUNT OUTPUT [ARGS...]: exit 1, one line naming INPUT with COUNT and the
# first position, no OUTPUT, and every --option of the hint is in TOOL --help.
refused() {
  local tool=$1 in=$2 count=$3 out=$4; shift 4
  expect_status 1 "$tool" "$@" -o "$out"
  [ "$(wc -l <"$T/stderr")" = 1 ] && ok || fail "$tool $*: not one line: $(cat "$T/stderr")"
  expect_stderr "^$tool: error: [^ ]*$in: $count non-finite .*first at x=[0-9]+, y=[0-9]+"
  expect_no_file "$out"
  local msg
  msg=$(cat "$T/stderr")
  "$tool" --help >help.txt 2>&1
  for opt in $(grep -oE -- '--[a-z][a-z0-9-]*' <<<"$msg" | sort -u); do
    grep -q -- "$opt" help.txt && ok || fail "$tool's hint names $opt, which $tool --help does not list: $msg"
  done
}

refused mkmip nan.exr 3 m.exr nan.exr
expect_status 0 mkmip nan.exr -o black.exr --fixnan black
[ "$(min_value black.exr)" = 0 ] && ok || fail "mkmip --fixnan black: min $(min_value black.exr), want 0"
expect_status 0 mkmip nan.exr -o box3.exr --fixnan box3
[ "$(min_value box3.exr)" = 0.5 ] && ok || fail "mkmip --fixnan box3: min $(min_value box3.exr), want 0.5"
[ "$(nonfinite_count box3.exr)" = 0 ] && ok || fail "mkmip --fixnan box3 left non-finite values"

refused mksat nan.exr 3 s.exr nan.exr
expect_status 0 mksat nan.exr -o s.exr --fixnan box3 --report s.json
grep -q '"repaired_nonfinite": 3' s.json && ok || fail "mksat report: $(grep repaired s.json)"

refused mknormal heights.exr 1 n.png heights.exr
expect_status 0 mknormal heights.exr -o n.png --fixnan box3 --report n.json
grep -q '"repaired_nonfinite": 1' n.json && ok || fail "mknormal report: $(grep repaired n.json)"
# box3 makes the field flat again: every normal the same (0, 0, 1).
oiiotool --stats n.png | awk '/Stats Min:/ {lo = $3 " " $4 " " $5} /Stats Max:/ {hi = $3 " " $4 " " $5}
  END {exit !(lo == hi && lo != "")}' && ok || fail "mknormal --fixnan box3: not flat: $(oiiotool --stats n.png | grep 'Stats M')"

refused texrender nan.exr 3 t.png nan.exr --size 16x12
expect_status 0 texrender nan.exr --size 16x12 -o t.png --fixnan black
refused texrender heights.exr 1 b.png --bump heights.exr --size 16x12
expect_status 0 texrender --bump heights.exr --size 16x12 -o b.png --fixnan box3
refused texrender nan.exr 3 sc.png --scene scene.json
expect_status 0 texrender --scene scene.json -o sc.png --fixnan box3
finish
