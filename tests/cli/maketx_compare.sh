# parvo-maketx against maketx, read back by the real client: the same command line through
# both, then OIIO's TextureSystem (tests/tools/parvo-texsys) reads the metadata it acts on
# (textureformat, wrapmodes, fingerprint, constant and average colour) and lookups from each.
# Box pyramids agree within half rounding; other filters within both tools' measured error
# against mkmip's double-precision reference (--report --compare). Skipped without maketx.
. "$(dirname "$0")/../lib/common.sh"
command -v maketx >/dev/null || { echo "SKIPPED: maketx is not installed"; exit 77; }
TS=$PARVO_TEST_BIN/parvo-texsys
CMP="python3 $PARVO_SOURCE_DIR/tests/lib/texsys_compare.py"

# Power-of-two inputs, so maketx's box halves texels exactly as parvo's does.
oiiotool --pattern noise:type=uniform:min=0:max=1 256x128 4 \
  --pattern checker:width=8:height=8:color1=0.05,0.1,0.2,1:color2=0.95,0.8,0.6,1 256x128 4 --mul \
  --ch R,G,B,A=1.0 -d half -o "$T/rgba.exr"
oiiotool "$T/rgba.exr" --ch R,G,B -d uint8 -o "$T/rgb.png"
oiiotool --pattern constant:color=0.25,0.5,0.75 200x120 3 -d float -o "$T/const.exr"
oiiotool --pattern noise:type=uniform:min=0:max=1:mono=1 128x128 3 -d uint16 -o "$T/grey.tif"
# An HDR lat-long map brighter in the north, so solid-angle weighting shows in coarse levels.
oiiotool --pattern checker:width=16:height=16:color1=0.2,0.4,0.6:color2=1,1,1 256x128 3 \
  --pattern fill:top=4,4,4:bottom=0.1,0.1,0.1 256x128 3 --mul --powc 2 -d half -o "$T/env.exr"

# same TOL IN OUT ARGS...: maketx and parvo-maketx with ARGS, compared through TextureSystem.
same() {
  local tol=$1 in=$2 out=$3; shift 3
  maketx "$@" "$T/$in" -o "$T/m_$out" >"$T/stderr" 2>&1 || { fail "maketx $*: $(cat "$T/stderr")"; return; }
  expect_status 0 parvo-maketx "$@" "$T/$in" -o "$T/p_$out"
  "$TS" "$T/m_$out" 5 >"$T/m_$out.txt" && "$TS" "$T/p_$out" 5 >"$T/p_$out.txt" || { fail "texsys $out"; return; }
  $CMP "$T/m_$out.txt" "$T/p_$out.txt" "$tol" >"$T/cmp" 2>&1 && ok || fail "$* ($out): $(cat "$T/cmp")"
}

# The renderer-cache line and the others, box filter: equal within half rounding.
same 1e-6 rgba.exr zip.exr -d half --compression zip
# DWAA: parvo codes tiles as DWAB does (Huffman, not zlib 9: 1/3 of the time) and OpenEXR stores
# a tile raw when that coding would not shrink it: coarse levels exact where maketx's are DWA's
# quantization (level 45: 2e-3 here); the finer levels are the same pixels (exr_tiled_codecs_test).
same 5e-3 rgba.exr dwaa.exr -d half --compression dwaa
same 1e-6 rgba.exr oiio.exr --oiio --checknan --unpremult
same 1e-6 rgb.png rgb.tx --wrap periodic
same 1e-6 rgb.png st.tx --swrap clamp --twrap mirror --tile 64 32
same 1e-6 rgba.exr tile.exr --tile 16 64
# PRMan's settings: separate planes and tiles by type, PixarTextureFormat (tags: mkmip_prman.sh).
same 1e-6 rgb.png prman.tx --prman
same 1e-6 rgba.exr prman.exr --prman -d half
same 1e-6 rgb.png prmeta.tx --prman-metadata
# Lat-long maps (environment() lookups): OpenEXR's border-sampled poles, TIFF's plain rows.
same 1e-6 env.exr env.exr --envlatl
same 1e-6 env.exr env.tx --envlatl --wrap black
grep -q "^info textureformat LatLong Environment" "$T/p_env.exr.txt" && grep -q "^info wrapmodes periodic,clamp" "$T/p_env.tx.txt" \
  && ok || fail "lat-long metadata"
grep -q "^env " "$T/p_env.tx.txt" && ok || fail "no environment lookups"
# maketx's detections, channel count and the attributes TextureSystem keeps.
same 1e-6 const.exr cc.exr --constant-color-detect
same 1e-6 const.exr cn.tx
same 1e-6 rgba.exr op.exr --opaque-detect
same 1e-6 grey.tif mono.tx --monochrome-detect
same 1e-6 rgba.exr two.exr --nchannels 2 --chnames X,Y --sattrib project demo
oiiotool --info -v "$T/p_two.exr" | grep -q 'project: "demo"' && ok || fail "--sattrib not written"
grep -q "^info channels 1" "$T/p_mono.tx.txt" && grep -q "^info channels 3" "$T/p_op.exr.txt" && ok || fail "detections"
grep -q "^info resolution 64x64" "$T/p_cc.exr.txt" && ok || fail "constant image is not one tile"

# measured NAME IN "MAKETX ARGS" "MKMIP ARGS": other filters agree within both tools' errors
# against the double-precision reference, as mkmip measures them with the same settings; and
# parvo-maketx's file is mkmip's.
measured() {
  local name=$1 in=$2 margs=$3 qargs=$4 tol
  maketx $margs "$T/$in" -o "$T/m_$name.exr" >/dev/null 2>&1 || { fail "maketx $margs"; return; }
  expect_status 0 mkmip "$T/$in" -o "$T/q_$name.exr" $qargs --colorspace raw --report "$T/$name.json" --compare "$T/m_$name.exr"
  tol=$(python3 -c "
import json, sys
L = json.load(open(sys.argv[1]))['levels']
print(1.5 * max(l['error']['max_abs'] + l['compare_error']['max_abs'] for l in L))" "$T/$name.json")
  expect_status 0 parvo-maketx $margs "$T/$in" -o "$T/p_$name.exr"
  idiff "$T/q_$name.exr" "$T/p_$name.exr" >/dev/null && ok || fail "parvo-maketx $margs is not mkmip $qargs"
  "$TS" "$T/m_$name.exr" 5 >"$T/m_$name.txt" && "$TS" "$T/p_$name.exr" 5 >"$T/p_$name.txt"
  $CMP "$T/m_$name.txt" "$T/p_$name.txt" "$tol" >"$T/cmp" 2>&1 && ok || fail "$name: $(cat "$T/cmp")"
}
# The quoted lanczos3 line (less -u and --colorconvert, below), and highlight compression on HDR
# (the fingerprints agree too: same pixels, same words, highlightcomp=1 among them).
measured l3 rgba.exr "--oiio --checknan --filter lanczos3 --unpremult" "-f lanczos3 --wrap clamp"
oiiotool --pattern checker:width=8:height=8:color1=0.05,0.1,0.2:color2=40,30,20 128x128 3 -d half -o "$T/hdr.exr"
measured hc hdr.exr "--filter lanczos3 --hicomp" "-f lanczos3 --wrap clamp --highlight-compression"
python3 -c "
import json, sys
L = json.load(open(sys.argv[1]))['levels']
assert max(l['error']['max_abs'] for l in L) < 0.05, 'hicomp levels drift from the reference'" "$T/hc.json" && ok || fail "hicomp error"

# --checknan: a NaN is an error in both (parvo's without asking), --fixnan repairs it first in both
# (black; box3 differs where non-finite texels touch: OIIO fills them in place, in scan order).
oiiotool "$T/rgba.exr" --fill:color=nan,0,0,1 4x4+8+8 -d half -o "$T/nan.exr"
maketx --checknan "$T/nan.exr" -o "$T/m_nan.exr" >/dev/null 2>&1 && fail "maketx took a NaN" || ok
expect_status 1 parvo-maketx --checknan "$T/nan.exr" -o "$T/p_nan.exr"
expect_stderr "non-finite"
expect_no_file "$T/p_nan.exr"
same 1e-6 nan.exr fix.exr --checknan --fixnan black

# -u: the second run finds its output up to date (the build key it recorded) and leaves it alone.
expect_status 0 parvo-maketx -u --oiio --filter lanczos3 "$T/rgba.exr" -o "$T/u.exr"
before=$(stat -c %Y.%N "$T/u.exr" 2>/dev/null; stat -c %y "$T/u.exr")
sleep 1
expect_status 0 parvo-maketx -u --oiio --filter lanczos3 "$T/rgba.exr" -o "$T/u.exr"
[ "$before" = "$(stat -c %Y.%N "$T/u.exr" 2>/dev/null; stat -c %y "$T/u.exr")" ] && ok || fail "-u rebuilt an up-to-date output"
expect_status 0 parvo-maketx -u --oiio --filter box "$T/rgba.exr" -o "$T/u.exr"
[ "$before" != "$(stat -c %Y.%N "$T/u.exr" 2>/dev/null; stat -c %y "$T/u.exr")" ] && ok || fail "-u kept an output of other options"

# What parvo-maketx does not do is one usage error naming the option, before any work.
while IFS='|' read -r want args; do
  [ -z "$args" ] && continue
  rm -f "$T/x.exr" "$T/x.tx"
  expect_status 2 parvo-maketx $args
  expect_stderr "$want"
  expect_no_file "$T/x.exr"
  expect_no_file "$T/x.tx"
done <<EOF2
no OpenColorIO config names it|--oiio --colorconvert sRGBB linear $T/rgba.exr -o $T/x.exr
--shadow is not supported|--shadow $T/rgba.exr -o $T/x.exr
--tile '0x32' must be|--tile 0 32 $T/rgba.exr -o $T/x.exr
--filter catmull-rom is not supported|--filter catmull-rom $T/rgba.exr -o $T/x.exr
--attrib gain 2: a numeric|--attrib gain 2 $T/rgba.exr -o $T/x.exr
-d sint16 is not supported|-d sint16 $T/rgba.exr -o $T/x.tx
--nomipmap is not supported for OpenEXR|--nomipmap $T/rgba.exr -o $T/x.exr
--format tiff is not supported|--format tiff $T/rgba.exr -o $T/x.exr
--sharpen -1: parvo sharpens|--sharpen -1 $T/rgba.exr -o $T/x.exr
--prman and --oiio are mutually exclusive|--prman --oiio $T/rgba.exr -o $T/x.tx
PRMan's 16-bit textures are signed|--prman -d uint16 $T/rgba.exr -o $T/x.tx
not expected|--no-such-option $T/rgba.exr -o $T/x.exr
no output file|$T/rgba.exr
EOF2
finish
