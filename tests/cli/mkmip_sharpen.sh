# mkmip --sharpen A (and parvo-maketx --sharpen): 0 changes no byte, a step edge overshoots by
# A·k at each level, the report measures the sharpened levels against the sharpened reference
# and times the mask, the fingerprint names it, bad amounts are usage errors.
. "$(dirname "$0")/../lib/common.sh"
cd "$T"
oiiotool --pattern noise 64x48 3 -d half -o n.exr
oiiotool --create 32x8 1 --fill:color=1 16x8+16+0 -d float -o step.exr

mkmip -q n.exr -o a.exr -f lanczos3 && mkmip -q n.exr -o b.exr -f lanczos3 --sharpen 0
cmp -s a.exr b.exr && ok || fail "--sharpen 0 changed the file"

# Every level is the source's level sharpened at its own scale: -A k and 1 + A k at the step.
mkmip -q step.exr -o 'lv%d.exr' --sharpen 0.5
for lv in 1 2 3; do
  stats=$(oiiotool --stats "lv$lv.exr" | awk '/Stats Min:/ {print $3} /Stats Max:/ {print $3}' | tr '\n' ' ')
  python3 - $stats <<'PY' && ok || fail "level $lv of a sharpened step: min/max $stats"
import math, sys
k = math.exp(-8 / 9) / (1 + 2 * math.exp(-8 / 9))
lo, hi = map(float, sys.argv[1:3])
sys.exit(0 if abs(lo + 0.5 * k) < 2e-6 and abs(hi - 1 - 0.5 * k) < 2e-6 else 1)
PY
done

mkmip -q n.exr -o s.exr -f lanczos3 --sharpen 0.8 --report s.json
mkmip -q n.exr -o u.exr -f lanczos3 --report u.json
python3 - s.json u.json <<'PY' && ok || fail "sharpened report (above)"
import json, sys
s, u = (json.load(open(p)) for p in sys.argv[1:])
assert s["settings"]["sharpen"] == 0.8 and u["settings"]["sharpen"] == 0, s["settings"]
assert 0 < s["seconds"]["sharpen"] <= s["seconds"]["build"], s["seconds"]
assert "sharpen" not in u["seconds"]
for l in s["levels"]:  # half levels: the sharpened result within half rounding of the sharpened reference
    assert l["error"]["max_abs"] < 1e-3, l
assert s["source"]["fingerprint"] != u["source"]["fingerprint"]
PY

for bad in -1 101 nan x; do
  expect_status 2 mkmip n.exr -o bad.exr --sharpen "$bad"
  expect_stderr "--sharpen"
  expect_status 2 parvo-maketx n.exr -o bad.exr --sharpen "$bad"
  expect_stderr "--sharpen"
done
expect_no_file bad.exr
expect_status 2 mkmip n.exr -o bad.exr --normal-map --sharpen 1
expect_stderr "not sharpened"

# parvo-maketx's --sharpen is mkmip's (maketx's own compounds down the chain: see the man page).
parvo-maketx n.exr -o pm.exr --filter lanczos3 --sharpen 0.8 && ok || fail "parvo-maketx --sharpen"
mkmip -q n.exr -o mk.exr -f lanczos3 --sharpen 0.8 --colorspace raw --wrap clamp --report mk.json
if command -v idiff >/dev/null; then
  idiff -a pm.exr mk.exr >/dev/null && ok || fail "parvo-maketx --sharpen levels differ from mkmip --sharpen's"
fi
finish
