#!/usr/bin/env bash
# mksat on the OpenEXR test images: NaN/Inf refused by default and repaired with --fixnan,
# float32 overflow detected (never written as inf), exact or within the stated bound otherwise.
set -u
bin=${PARVO_BIN:?}/mksat
tmp=${PARVO_TEST_TMP:?}
dir=${PARVO_CORPUS:-}/openexr-images/TestImages
if [ -z "${PARVO_CORPUS:-}" ] || [ ! -f "$dir/AllHalfValues.exr" ] || [ ! -f "$dir/WideFloatRange.exr" ] ||
   [ ! -f "$dir/BrightRingsNanInf.exr" ]; then
  echo "skipped: the corpus (\$PARVO_CORPUS/openexr-images/TestImages) is absent"
  exit 77
fi
rm -rf "$tmp" && mkdir -p "$tmp" && cd "$tmp" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }

# report FILE.json PYTHON-ASSERTIONS: checks on the report r
report() {
  python3 - "$1" "$2" <<'PY' || fail "report $1: $2"
import json, sys
r = json.load(open(sys.argv[1]))
q = {x["query"]: x for x in r["error"]["queries"]}
assert r["error"]["all_within_bound"], [x for x in q.values() if not x["within_bound"]]
assert r["table_nonfinite_entries"] == 0
exec(sys.argv[2])
PY
}
# no_nonfinite FILE: the table holds no NaN or Inf
no_nonfinite() {
  local s
  s=$(oiiotool --stats "$1" 2>&1) || fail "oiiotool --stats $1"
  echo "$s" | grep -E "NanCount|InfCount" | grep -vqE "Count:( 0)+ *$" && fail "$1 holds NaN/Inf: $s"
  return 0
}

# AllHalfValues: every half bit pattern, 2046 NaN and 2 Inf per channel.
"$bin" "$dir/AllHalfValues.exr" -o a.exr 2>err.txt
[ $? = 1 ] || fail "AllHalfValues accepted with NaN"
grep -q "mksat: error: .*6144 non-finite values (first at x=" err.txt || fail "AllHalfValues message: $(cat err.txt)"
[ ! -e a.exr ] || fail "AllHalfValues left an output"
"$bin" "$dir/AllHalfValues.exr" -o a.exr --fixnan black --report a.json -q || fail "AllHalfValues --fixnan black"
no_nonfinite a.exr
report a.json 'assert r["repaired_nonfinite"] == 6144 and r["storage"] == "exact64"
for k in ["box_sum 1x1", "box_sum 8x8", "box_sum 64x64", "box_sum full"]:
    assert q[k]["max_abs_error"] == 0, q[k]   # half values are exact in fixed point'

# BrightRingsNanInf: refused, then repaired from the neighbours.
"$bin" "$dir/BrightRingsNanInf.exr" -o b.exr 2>err.txt
[ $? = 1 ] || fail "BrightRingsNanInf accepted"
grep -q "18 non-finite values" err.txt || fail "BrightRingsNanInf message: $(cat err.txt)"
"$bin" "$dir/BrightRingsNanInf.exr" -o b.exr --fixnan box3 --report b.json -q || fail "BrightRingsNanInf --fixnan box3"
no_nonfinite b.exr
report b.json 'assert r["repaired_nonfinite"] == 18 and q["box_sum full"]["max_abs_error"] == 0'

# WideFloatRange: +-1.7e38 floats overflow float32 sums. Asked for float32: an error, no file.
"$bin" "$dir/WideFloatRange.exr" -o w.exr --mode float32 2>err.txt
[ $? = 1 ] || fail "WideFloatRange float32 accepted"
grep -q "overflows" err.txt || fail "WideFloatRange message: $(cat err.txt)"
[ ! -e w.exr ] || fail "WideFloatRange float32 left an output"
# Automatic: float64 instead, said so, within the stated bound.
"$bin" "$dir/WideFloatRange.exr" -o w.exr --report w.json 2>err.txt || fail "WideFloatRange auto"
grep -q "warning: float32 would overflow" err.txt || fail "no overflow warning: $(cat err.txt)"
no_nonfinite w.exr
report w.json 'assert r["storage"] == "float64" and "overflow" in r["storage_note"]'
"$bin" "$dir/WideFloatRange.exr" -o w2.exr --mode exact128 --report w2.json -q || fail "WideFloatRange fixed point"
report w2.json 'assert r["storage"] == "exact128"'
echo "sat_corpus: ok"
