# mknormal on real files, chained into mkmip --normal-map; option and file errors.
. "$(dirname "$0")/../lib/common.sh"

# A 16-bit height map (a bump made by oiiotool: a blurred white square) and an 8-bit one.
oiiotool --create 96x64 1 --fill:color=1 40x24+28+20 --blur 15x15 -d uint16 -o "$T/h16.png"
oiiotool "$T/h16.png" -d uint8 -o "$T/h8.png"
oiiotool --pattern constant:color=0.5 16x8 1 -d uint8 -o "$T/flat.png"

# Normal map: 16-bit unsigned RGB; flat 8-bit -> 128,128,255 everywhere.
expect_status 0 mknormal "$T/h16.png" -o "$T/n.png"
oiiotool --info "$T/n.png" | grep -Eq "96 x +64, 3 channel, uint16" && ok || fail "n.png: $(oiiotool --info "$T/n.png")"
expect_status 0 mknormal "$T/flat.png" -o "$T/flat_n.png"
[ "$(oiiotool --dumpdata "$T/flat_n.png" | grep -c '): 128 128 255 ')" = 128 ] && ok || fail "flat is not 128,128,255"
# Signs on the bump's flanks in both conventions (gl: G > 0.5 above the bump).
g_at() { oiiotool --dumpdata "$1" 2>/dev/null | awk -v p="Pixel ($2, $3):" -v c="$4" 'index($0, p) {print $(4 + c)}'; }
expect_status 0 mknormal "$T/h16.png" -o "$T/gl.exr" -e float
expect_status 0 mknormal "$T/h16.png" -o "$T/dx.exr" -e float --convention dx
[ "$(echo "$(g_at "$T/gl.exr" 48 18 1) > 0" | bc -l)" = 1 ] && ok || fail "gl G on upper flank: $(g_at "$T/gl.exr" 48 18 1)"
[ "$(echo "$(g_at "$T/dx.exr" 48 18 1) < 0" | bc -l)" = 1 ] && ok || fail "dx G on upper flank"
[ "$(echo "$(g_at "$T/gl.exr" 70 32 0) > 0" | bc -l)" = 1 ] && ok || fail "R on +x flank"
# Other outputs: derivative map, maketx's bumpslopes layout, xy.
expect_status 0 mknormal "$T/h16.png" -o "$T/d.exr" --output-kind derivative
oiiotool --info -v "$T/d.exr" | grep -q "channel list: dhdu, dhdv" && ok || fail "derivative channels"
expect_status 0 mknormal "$T/h16.png" -o "$T/bs.exr" --output-kind bumpslopes
oiiotool --info -v "$T/bs.exr" | grep -q "b0_h, b1_dhds, b2_dhdt, b3_dhds2, b4_dhdt2, b5_dh2dsdt" && ok || fail "bumpslopes channels"
expect_status 0 mknormal "$T/h8.png" -o "$T/xy.png" -e xy -k gaussian --sigma 2 --wrap periodic,clamp
oiiotool --info "$T/xy.png" | grep -q "2 channel, uint8" && ok || fail "xy: $(oiiotool --info "$T/xy.png")"
# Quantization warning on 8-bit heights with a big strength; silenced by -q.
expect_status 0 mknormal "$T/h8.png" -o "$T/steep.png" --height-range 0.5 --tile-size 0.1
expect_stderr "^mknormal: warning: 8-bit heights"
expect_status 0 mknormal -q "$T/h8.png" -o "$T/steep.png" --height-range 0.5 --tile-size 0.1
[ ! -s "$T/stderr" ] && ok || fail "-q still printed: $(cat "$T/stderr")"
# Pipes and the report.
cat "$T/h8.png" | mknormal - -o - --format png >"$T/piped.png" 2>"$T/stderr" && ok || fail "pipe: $(cat "$T/stderr")"
# Between tools the stream is uncompressed unless --compression says otherwise; files get zip.
for f in exr tif; do
  mknormal "$T/h8.png" -o - --format $f 2>"$T/stderr" | mkmip - -o "$T/piped_$f.tx" 2>>"$T/stderr" && ok || fail "pipe $f: $(cat "$T/stderr")"
  mknormal "$T/h8.png" -o - --format $f >"$T/stream.$f" && oiiotool --info -v "$T/stream.$f" | grep -q 'compression: "none"' &&
    ok || fail "$f stream is compressed: $(oiiotool --info -v "$T/stream.$f" | grep compression)"
  mknormal "$T/h8.png" -o - --format $f --compression-level 2 >"$T/stream.$f" &&
    oiiotool --info -v "$T/stream.$f" | grep -q 'compression: "zip' && ok || fail "$f --compression-level 2 stream is not zip"
  mknormal "$T/h8.png" -o "$T/file.$f" && oiiotool --info -v "$T/file.$f" | grep -q 'compression: "zip' && ok || fail "$f file is not zip"
done
expect_status 0 mknormal "$T/h16.png" -o "$T/r.png" --report "$T/r.json"
expect_status 0 mknormal "$T/h16.png" -o "$T/r2.png" --report "$T/r2.json" --check-analytic
grep -q '"max_direction_deg"' "$T/r2.json" && ok || fail "report lacks the analytic check"
expect_status 0 mknormal "$T/h16.png" -o "$T/r3.exr" --output-kind derivative --report "$T/r3.json" --check-analytic
grep -q 'not applicable' "$T/r3.json" && grep -q '"throughput_mpixel_s"' "$T/r3.json" && ok || fail "r3 report"
expect_status 2 mknormal "$T/h16.png" -o "$T/x.png" --check-analytic
for key in '"throughput_mpixel_s"' '"convert"' '"error_vs_double"' '"max_deg"' '"strength"' '"peak_mib"'; do
  grep -q "$key" "$T/r.json" && ok || fail "report lacks $key"
done

# mkmip --bumpslopes is the chain mknormal --output-kind bumpslopes | mkmip, pixel for pixel.
expect_status 0 mkmip --bumpslopes "$T/h16.png" -o "$T/bs1.tx"
mknormal "$T/h16.png" --output-kind bumpslopes -o - | mkmip - --colorspace raw -o "$T/bs2.tx" 2>"$T/stderr" && ok ||
  fail "bumpslopes chain: $(cat "$T/stderr")"
oiiotool --info "$T/bs1.tx" | grep -q "6 channel, float tiff (+mipmap)" && ok || fail "bs1.tx: $(oiiotool --info "$T/bs1.tx")"
for k in 0 3 6; do
  oiiotool "$T/bs1.tx" --selectmip $k "$T/bs2.tx" --selectmip $k --diff --fail 0 --failpercent 0 >/dev/null && ok ||
    fail "--bumpslopes level $k differs from the chain"
done
# Chain: normal map -> normal-map pyramid with roughness.
expect_status 0 mkmip --normal-map "$T/n.png" -o "$T/n.tx"
[ "$(mip_sizes "$T/n.tx")" = "96x64 48x32 24x16 12x8 6x4 3x2 1x1" ] && ok || fail "n.tx levels: $(mip_sizes "$T/n.tx")"
oiiotool --info "$T/n.tx" | grep -q "4 channel, uint16" && ok || fail "n.tx: no fourth channel"
expect_status 0 mkmip --normal-map "$T/n.png" -o "$T/nt.exr"
oiiotool --info -v "$T/nt.exr" | grep -q "channel list: R, G, B, toksvig" && ok || fail "no toksvig channel"
expect_status 0 mkmip --normal-map --roughness vmf "$T/gl.exr" -o "$T/n.exr" --report "$T/m.json"
oiiotool --info -v "$T/n.exr" | grep -q "kappa" && ok || fail "no kappa channel"
grep -q '"roughness": "vmf"' "$T/m.json" && ok || fail "mkmip report lacks the roughness mapping"
expect_status 2 mkmip --normal-map "$T/n.png" -o "$T/x.exr" --roughness beckmann
expect_stderr "none, toksvig, vmf, length"
expect_status 2 mkmip --normal-map "$T/n.png" -o "$T/x.exr" --layout rip

# Errors: usage -> 2 listing choices, runtime -> 1 naming the file; no output left behind.
expect_status 2 mknormal "$T/h16.png" -o "$T/x.png" -k roberts
expect_stderr "central, sobel, prewitt, scharr, gaussian"
expect_status 2 mknormal "$T/h16.png" -o "$T/x.png" --convention metal
expect_stderr "gl, dx"
expect_status 2 mknormal "$T/h16.png" -o "$T/x.png" -e rgb
expect_stderr "unsigned, signed, xy, float"
expect_status 2 mknormal "$T/h16.png" -o "$T/x.png" --wrap repeat
expect_stderr "black, clamp, periodic, mirror"
expect_status 2 mknormal "$T/h16.png" -o "$T/x.png" --scale nan
expect_status 2 mknormal "$T/h16.png" -o "$T/x.png" --texel-size 1 --tile-size 2
expect_status 2 mknormal "$T/h16.png" -o "$T/h16.png"
expect_no_file "$T/x.png"
expect_status 1 mknormal "$T/missing.png" -o "$T/x.png"
expect_stderr "^mknormal: error: .*missing.png: No such file or directory"
expect_no_file "$T/x.png"
expect_status 1 mknormal "$T/h16.png" -o "$T/x.png" -c a
expect_stderr "^mknormal: error: .*h16.png: no channel 'a'"
expect_no_file "$T/x.png"
finish
