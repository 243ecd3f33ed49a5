# mkmip --colorconvert "sRGB - Texture" ACEScg against maketx --colorconvert with the same config
# (tests/data/ocio/config.ocio), read through OIIO's TextureSystem: level 0 the same to half
# rounding, and every level's error against mkmip's double-precision reference no worse than
# maketx's. Skipped without maketx or without OpenColorIO in parvo.
. "$(dirname "$0")/../lib/common.sh"
cfg=${PARVO_SOURCE_DIR:?}/tests/data/ocio/config.ocio
command -v maketx >/dev/null || { echo "SKIPPED: maketx not found"; exit 77; }
diff_tool=${PARVO_TEST_BIN:?}/parvo-texsys-diff
oiiotool --pattern noise:type=uniform:min=0:max=1 256x256 3 -d uint8 -o "$T/in.png"
if ! mkmip "$T/in.png" -o "$T/probe.exr" --colorspace ACEScg --ocio-config "$cfg" 2>"$T/stderr"; then
  grep -q "built without OpenColorIO" "$T/stderr" && { echo "SKIPPED: parvo built without OpenColorIO"; exit 77; }
fi

maketx --colorconfig "$cfg" --colorconvert "sRGB - Texture" ACEScg -d half --filter box "$T/in.png" -o "$T/maketx.exr" \
  >/dev/null 2>&1 && ok || fail "maketx failed"
expect_status 0 mkmip "$T/in.png" -o "$T/parvo.exr" --colorconvert "sRGB - Texture" ACEScg --ocio-config "$cfg" \
  -d half --filter box --report "$T/r.json" --compare "$T/maketx.exr"
"$diff_tool" "$T/parvo.exr" "$T/maketx.exr" >"$T/diff.txt" && ok || fail "TextureSystem could not read both"
awk '$2 == 0 { found = 1; split($5, u, "="); if (u[2] + 0 > 1) exit 1 } END { exit !found }' "$T/diff.txt" && ok ||
  fail "level 0 differs from maketx's by more than half rounding: $(head -1 "$T/diff.txt")"
# parvo-maketx takes maketx's own spelling of the same line and writes mkmip's file.
expect_status 0 parvo-maketx --colorconfig "$cfg" --colorconvert "sRGB - Texture" ACEScg -d half --filter box \
  "$T/in.png" -o "$T/pm.exr"
"$diff_tool" "$T/pm.exr" "$T/maketx.exr" >"$T/pdiff.txt" && ok || fail "TextureSystem could not read parvo-maketx's"
awk '$2 == 0 { found = 1; split($5, u, "="); if (u[2] + 0 > 1) exit 1 } END { exit !found }' "$T/pdiff.txt" && ok ||
  fail "parvo-maketx level 0 differs from maketx's: $(head -1 "$T/pdiff.txt")"
python3 - "$T/r.json" <<'PY' && ok || fail "a level's error is worse than maketx's: $(cat "$T/r.json" | head -c 600)"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["settings"]["colorconvert"]["to"] == "ACEScg", r["settings"]
levels = r["levels"]
assert len(levels) == 9 and all("compare_error" in lv for lv in levels), levels
for lv in levels:
    ours, theirs = lv["error"], lv["compare_error"]
    for k in ("rmse", "max_abs"):
        assert ours[k] <= theirs[k] * (1 + 1e-6) + 1e-9, (lv["level"], k, ours[k], theirs[k])
PY
finish
