#!/usr/bin/env bash
# mksat on the command line: exit codes and messages, no partial output, output==input refused,
# standard output, and the report's fields.
set -u
bin=${PARVO_BIN:?}/mksat
tmp=${PARVO_TEST_TMP:?}
rm -rf "$tmp" && mkdir -p "$tmp" && cd "$tmp" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v oiiotool >/dev/null || { echo "oiiotool (openimageio-tools) is needed to make test inputs"; exit 77; }

# expect CODE "stderr pattern" ARGS... : exit status and message
expect() {
  local code=$1 pattern=$2
  shift 2
  "$bin" "$@" >out.txt 2>err.txt
  local rc=$?
  [ "$rc" = "$code" ] || fail "mksat $* exited $rc, expected $code: $(cat err.txt)"
  grep -q -e "$pattern" err.txt || fail "mksat $*: stderr lacks '$pattern': $(cat err.txt)"
}

oiiotool --pattern noise:type=uniform:min=0:max=1 67x45 3 -d uint8 -o in.png || fail "cannot make in.png"
oiiotool --pattern noise:type=uniform:min=0:max=1 31x17 1 -d half -o in.exr || fail "cannot make in.exr"

# Success: EXR with UINT channels and the layout attribute.
"$bin" in.png -o t.exr || fail "plain run"
oiiotool --info -v t.exr | grep -q "parvo:sat" || fail "no parvo:sat attribute"
oiiotool --info t.exr | grep -q "uint" || fail "exact32 table is not UINT"
"$bin" in.exr -o h.exr -q || fail "half input"
oiiotool --info -v h.exr | grep -q 'w1.Y' || fail "exact64 words not named w0/w1"

# Bad options: exit 2 and the choices listed.
expect 2 "auto, exact32, exact64, exact128, float32, float64" in.png -o x.exr --mode fast
expect 2 "none, black, box3" in.png -o x.exr --fixnan maybe
expect 2 "order" in.png -o x.exr --order 4
expect 2 "usage error" in.png -o x.exr --bogus
expect 2 "usage error" in.png
expect 2 "OpenEXR" in.png -o x.tif
expect 2 "memory size" in.png -o x.exr --max-memory lots
expect 2 "order 2 tables need exact storage" in.png -o x.exr --order 2 --mode float32
[ ! -e x.exr ] && [ ! -e x.tif ] || fail "a refused run left an output file"

# Runtime errors: "mksat: error: FILE: reason", exit 1, no output.
expect 1 "mksat: error: missing.png: No such file or directory" missing.png -o m.exr
printf 'this is not an image' > junk.png
expect 1 "mksat: error: junk.png: " junk.png -o j.exr
: > empty.exr
expect 1 "mksat: error: empty.exr: empty file" empty.exr -o e.exr
expect 1 "memory cap" in.png -o c.exr --max-memory 10K
[ ! -e m.exr ] && [ ! -e j.exr ] && [ ! -e e.exr ] && [ ! -e c.exr ] || fail "a failed run left an output file"
ls -a | grep -q parvo-tmp && fail "a temporary file was left behind"

# The output may not be the input (also through a link); the input stays untouched.
cp in.exr keep.exr
expect 2 "would overwrite input" in.exr -o in.exr
ln -s in.exr link.exr
expect 2 "would overwrite input" in.exr -o link.exr
cmp -s in.exr keep.exr || fail "input changed"

# Standard input and output.
"$bin" - -o - < in.png > s.exr || fail "stdin/stdout"
oiiotool --info -v s.exr | grep -q "parvo:sat" || fail "stdout table unreadable"

# Report: JSON with the documented fields; every measured error within its bound.
"$bin" in.png -o r.exr --order 2 --report r.json --samples 50 || fail "report run"
python3 - r.json <<'PY' || fail "report fields"
import json, sys
r = json.load(open(sys.argv[1]))
for k in ["tool", "version", "input", "output", "storage", "storage_note", "order", "table_mib", "offset",
          "bounds", "seconds", "build_gpix_per_s", "peak_mib", "error", "repaired_nonfinite", "table_nonfinite_entries"]:
    assert k in r, k
assert r["tool"] == "mksat" and r["storage"] == "exact64" and r["order"] == 2
assert r["input"]["width"] == 67 and r["input"]["type"] == "uint8"
for k in ["read", "build", "write", "measure", "total"]:
    assert r["seconds"][k] >= 0, k
names = [q["query"] for q in r["error"]["queries"]]
for want in ["box_sum 1x1", "box_sum 8x8", "box_sum 64x64", "box_sum full", "bspline_average (orders 2..order)"]:
    assert want in names, want
for q in r["error"]["queries"]:
    assert q["within_bound"], q
    if q["query"].startswith("box_sum"):
        assert q["max_abs_error"] == 0 and q["wrong_integer_sums"] == 0, q
assert r["error"]["all_within_bound"]
PY

# --quiet silences warnings; --help names the modes; --version.
oiiotool --pattern constant:color=1 300x300 1 -d uint16 -o big.png || fail "cannot make big.png"  # 65535 x 90000 > 2^32
"$bin" big.png -o big.exr --mode exact32 2>warn.txt || fail "exact32 big"
grep -q "mksat: warning: .*wrap" warn.txt || fail "no wrap warning: $(cat warn.txt)"
"$bin" big.png -o big.exr --mode exact32 -q 2>warn.txt || fail "exact32 big quiet"
[ ! -s warn.txt ] || fail "--quiet printed: $(cat warn.txt)"
"$bin" --help >help.txt 2>&1 && grep -q "exact128" help.txt || fail "--help lacks the modes"
"$bin" --version | grep -q "mksat (parvo)" || fail "--version"
echo "mksat_cli: ok"
