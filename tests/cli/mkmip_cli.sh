# mkmip on real files: every layout, pipes, the options' errors, the report.
. "$(dirname "$0")/../lib/common.sh"

oiiotool --pattern checker:width=8:height=8 517x300 3 -d uint8 -o "$T/in.png"
oiiotool --pattern fill:topleft=0,0,0,1:topright=1,0,0,1:bottomleft=0,1,0,0:bottomright=0,0,1,1 64x48 4 -d half -o "$T/rgba.exr"

# Layouts: tiled MIP TIFF (.tx) and EXR, RIP EXR, Williams, one file per level.
expect_status 0 mkmip "$T/in.png" -o "$T/out.tx"
[ "$(mip_sizes "$T/out.tx")" = "517x300 258x150 129x75 64x37 32x18 16x9 8x4 4x2 2x1 1x1" ] && ok || fail "tx levels: $(mip_sizes "$T/out.tx")"
oiiotool --info -v "$T/out.tx" | grep -q 'textureformat: "Plain Texture"' && ok || fail "tx lacks textureformat"
oiiotool --info -v "$T/out.tx" | grep -q 'wrapmodes: "clamp,clamp"' && ok || fail "tx lacks wrapmodes"
expect_status 0 mkmip "$T/rgba.exr" -o "$T/mip.exr" --wrap periodic,mirror --round up
[ "$(mip_sizes "$T/mip.exr")" = "64x48 32x24 16x12 8x6 4x3 2x2 1x1" ] && ok || fail "exr levels: $(mip_sizes "$T/mip.exr")"
oiiotool --info -v "$T/mip.exr" | grep -q 'wrapmodes: "periodic,mirror"' && ok || fail "exr wrapmodes"
oiiotool --info -v "$T/mip.exr" | grep -q 'openexr:roundingmode: 1' && ok || fail "exr rounding mode not recorded"
idiff "$T/rgba.exr" "$T/mip.exr" >/dev/null && ok || fail "level 0 changed"
expect_status 0 mkmip "$T/rgba.exr" -o "$T/rip.exr" --layout rip
# Compression levels reach every EXR writer (parvo's tiled MIP, OpenEXR's for RIP and dwaa) with
# the same pixels; a zip level is smaller or equal at 9 than at 1.
for args in "-o $T/z1.exr --compression-level 1" "-o $T/z9.exr --compression zip --compression-level 9" \
  "-o $T/zr.exr --layout rip --compression-level 2" "-o $T/zd.exr --compression dwaa --compression-level 90"; do
  expect_status 0 mkmip "$T/rgba.exr" $args
done
idiff "$T/z1.exr" "$T/z9.exr" >/dev/null && ok || fail "zip:1 and zip:9 pyramids differ"
[ "$(stat -c %s "$T/z9.exr")" -le "$(stat -c %s "$T/z1.exr")" ] && ok || fail "zip:9 is larger than zip:1"
oiiotool --info -v "$T/zd.exr" | grep -q 'compression: "dwaa' && ok || fail "dwaa level lost the codec"
expect_status 2 mkmip "$T/rgba.exr" -o "$T/x.exr" --compression piz --compression-level 3
# The RIP report: every (lx, ly) level with its size, time and error against the direct reference.
expect_status 0 mkmip "$T/rgba.exr" -o "$T/rip2.exr" --layout rip --filter lanczos3 --report "$T/rip.json"
python3 - "$T/rip.json" <<'PY' && ok || fail "RIP report lacks per-level errors"
import json, math, sys
r = json.load(open(sys.argv[1])); L = r["levels"]
assert len(L["rip"]) == L["x"] * L["y"], L
for e in L["rip"]:
    assert e["width"] >= 1 and e["height"] >= 1 and e["seconds"] >= 0
    for k in ("error", "direct_error" if r["settings"]["construction"] == "cascade" else "cascade_error"):
        assert math.isfinite(e[k]["rmse"]) and e[k]["rmse"] < 0.05, (e, k)
top = [e for e in L["rip"] if e["lx"] == 0 and e["ly"] == 0][0]
assert (top["width"], top["height"]) == (L["rip"][0]["width"], L["rip"][0]["height"])
PY
exrheader "$T/rip.exr" 2>/dev/null | grep -qi "ripmap" && ok || { oiiotool --info -v "$T/rip.exr" | grep -qi rip && ok || fail "no RIP map header"; }
expect_status 0 mkmip "$T/in.png" -o "$T/w.png" --layout williams
[ "$(oiiotool --info "$T/w.png" | sed -E 's/^[^:]*: *([0-9]+) x +([0-9]+).*/\1x\2/')" = "1034x600" ] && ok || fail "williams size"
expect_status 0 mkmip "$T/in.png" -o "$T/level_%d.png"
for k in 0 1 9; do expect_file "$T/level_$k.png"; done
expect_no_file "$T/level_10.png"
[ "$(oiiotool --info "$T/level_1.png" | sed -E 's/^[^:]*: *([0-9]+) x +([0-9]+).*/\1x\2/')" = "258x150" ] && ok || fail "level_1 size"
expect_status 0 mkmip "$T/in.png" -o "$T/part.tx" --finest 2 --coarsest 4
[ "$(mip_sizes "$T/part.tx")" = "129x75 64x37 32x18" ] && ok || fail "partial chain: $(mip_sizes "$T/part.tx")"
expect_status 0 mkmip "$T/in.png" -o "$T/u16.tif" -d uint16
oiiotool --info "$T/u16.tif" | grep -q uint16 && ok || fail "-d uint16 not honoured"

# Pipes: standard input and output.
cat "$T/in.png" | mkmip - -o - --format exr >"$T/piped.exr" 2>"$T/stderr" && ok || fail "pipe: $(cat "$T/stderr")"
[ "$(mip_sizes "$T/piped.exr" | wc -w)" = 10 ] && ok || fail "piped output has $(mip_sizes "$T/piped.exr")"

# Report: per-level error against the double-precision direct reference, both constructions.
expect_status 0 mkmip "$T/in.png" -o "$T/rep.tx" -f lanczos3 --report "$T/rep.json" --compare "$T/out.tx"
# Lanczos-3 builds directly by default, so the other construction measured is the cascade.
for key in '"levels"' '"error"' '"cascade_error"' '"compare_error"' '"rmse"' '"cascade_build_seconds"' '"peak_mib"'; do
  grep -q "$key" "$T/rep.json" && ok || fail "report lacks $key"
done

# Errors: runtime -> 1 with "mkmip: error: FILE: reason", usage -> 2 listing choices; no output.
expect_status 1 mkmip "$T/missing.png" -o "$T/x.exr"
expect_stderr "^mkmip: error: .*missing.png: No such file or directory"
expect_no_file "$T/x.exr"
printf 'not an image' >"$T/garbage.png"
expect_status 1 mkmip "$T/garbage.png" -o "$T/x.exr"
expect_stderr "^mkmip: error: .*garbage.png: "
expect_no_file "$T/x.exr"
: >"$T/empty.exr"
expect_status 1 mkmip "$T/empty.exr" -o "$T/x.exr"
expect_stderr "empty file"
expect_status 1 mkmip "$T" -o "$T/x.exr"
expect_stderr "is a directory"
expect_status 2 mkmip "$T/in.png" -o "$T/x.exr" -f sinc
expect_stderr "box, triangle, lanczos3, kaiser, mitchell, bspline, gaussian"
expect_status 2 mkmip "$T/in.png" -o "$T/x.exr" --wrap repeat
expect_stderr "black, clamp, periodic, mirror"
expect_status 2 mkmip "$T/in.png" -o "$T/x.exr" --coverage nan
expect_status 2 mkmip "$T/in.png" -o "$T/x.exr" --coverage -1
expect_status 2 mkmip "$T/in.png" -o "$T/x.exr" --tile 3
expect_status 2 mkmip "$T/in.png" -o "$T/x.exr" --finest 5 --coarsest 2
expect_status 2 mkmip "$T/in.png" -o "$T/x.exr" --compare "$T/out.tx"
expect_status 2 mkmip "$T/in.png" -o "$T/x.exr" --max-memory lots
expect_no_file "$T/x.exr"
cp "$T/in.png" "$T/same.png"
expect_status 2 mkmip "$T/same.png" -o "$T/same.png"
expect_stderr "would overwrite input"
cmp -s "$T/in.png" "$T/same.png" && ok || fail "input was touched"
expect_status 1 mkmip "$T/in.png" -o "$T/x.exr" --max-memory 1K
expect_stderr "over the memory cap of 0 MiB \(--max-memory\)$"
oiiotool --pattern constant:color=0.5 8x8 1 -d half -o "$T/gray.exr"
expect_status 2 mkmip "$T/gray.exr" -o "$T/w2.exr" --layout williams
expect_stderr "Williams layout holds RGB"
ls "$T"/.*parvo-tmp* >/dev/null 2>&1 && fail "temporary files left behind" || ok

# A failed run leaves an existing destination untouched.
cp "$T/out.tx" "$T/keep.tx"
expect_status 2 mkmip "$T/in.png" -o "$T/keep.tx" -f nope
cmp -s "$T/out.tx" "$T/keep.tx" && ok || fail "destination changed by a failed run"

expect_status 0 mkmip --version
expect_status 0 mkmip --help
finish
