# Colour spaces of an OpenColorIO config (tests/data/ocio/config.ocio): mkmip and mksat's
# --colorspace NAME, --colorconvert FROM TO, --ocio-config and $OCIO; the errors; the names the
# outputs record. A build without OpenColorIO (PARVO_OCIO=OFF) is checked for its one error.
. "$(dirname "$0")/../lib/common.sh"
cfg=${PARVO_SOURCE_DIR:?}/tests/data/ocio/config.ocio
unset OCIO

oiiotool --pattern noise:type=uniform:min=0:max=1 64x32 3 -d uint8 -o "$T/in.png"
oiiotool --pattern fill:topleft=0,0,0,1:topright=1,0,0,1:bottomleft=0,1,0,0:bottomright=0,0,1,1 32x32 4 -d uint8 -o "$T/rgba.png"

# The four built-in words need no config, with or without OpenColorIO.
expect_status 0 mkmip "$T/in.png" -o "$T/builtin.exr" --colorspace srgb
mkmip "$T/in.png" -o "$T/x.exr" --colorspace ACEScg --ocio-config "$cfg" 2>"$T/stderr"
if grep -q "built without OpenColorIO" "$T/stderr"; then
  for args in "--colorspace ACEScg" "--colorconvert srgb_tx ACEScg" "--ocio-config $cfg"; do
    expect_status 2 mkmip "$T/in.png" -o "$T/x.exr" $args
    expect_stderr "^mkmip: usage error: parvo was built without OpenColorIO"
  done
  expect_no_file "$T/x.exr"
  finish
fi
rm -f "$T/x.exr"

# A space as the input's: filtered in scene_linear, the output says which space it is in.
expect_status 0 mkmip "$T/in.png" -o "$T/cg.exr" --colorspace "sRGB - Texture" --ocio-config "$cfg" --report "$T/cg.json"
oiiotool --info -v "$T/cg.exr" | grep -q 'oiio:ColorSpace: "sRGB - Texture"' && ok || fail "EXR lacks its colour space name"
python3 - "$T/cg.json" <<'PY' && ok || fail "report lacks the conversion"
import json, sys
r = json.load(open(sys.argv[1])); c = r["settings"]["colorconvert"]
assert c["from"] == c["to"] == "sRGB - Texture" and c["working"] == "ACEScg", c
assert r["input"]["colorspace"] == "sRGB - Texture", r["input"]
for lv in r["levels"]:
    assert lv["error"]["max_abs"] < 0.01, lv
PY
# sRGB - Texture in and out keeps 8-bit level 0 exactly (decoded and re-encoded in float).
oiiotool "$T/cg.exr" --subimage 0 -d uint8 -o "$T/l0.png" 2>/dev/null && idiff "$T/in.png" "$T/l0.png" >/dev/null && ok || fail "level 0 changed"
# $OCIO stands for --ocio-config; roles and aliases name spaces.
OCIO=$cfg expect_status 0 mkmip "$T/in.png" -o "$T/conv.exr" --colorconvert srgb_tx scene_linear -d half
oiiotool --info -v "$T/conv.exr" | grep -q 'oiio:ColorSpace: "ACEScg"' && ok || fail "conversion lacks ACEScg"
# Data spaces stay untouched: level 0 is the input as stored, named Raw.
expect_status 0 mkmip "$T/in.png" -o "$T/raw.exr" --colorspace data --ocio-config "$cfg"
expect_status 0 mkmip "$T/in.png" -o "$T/raw0.exr" --colorspace raw
idiff "$T/raw.exr" "$T/raw0.exr" >/dev/null && ok || fail "a data space changed the values"
oiiotool --info -v "$T/raw.exr" | grep -q 'oiio:ColorSpace: "Raw"' && ok || fail "data space not named"
# Alpha stays coverage: an RGBA texture keeps its alpha through the conversion.
expect_status 0 mkmip "$T/rgba.png" -o "$T/rgba.exr" --colorconvert "sRGB - Texture" ACEScg --ocio-config "$cfg"
# mksat --texture sums the scene_linear values.
expect_status 0 mksat "$T/in.png" -o "$T/sat.exr" --texture --colorspace "sRGB - Texture" --ocio-config "$cfg" --report "$T/sat.json"
python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['source_colorspace']=='linear', r" "$T/sat.json" && ok || fail "mksat did not sum linear values"

# Bad input: one line, exit 2 before any work (or 1 for a file that is no config).
expect_status 2 mkmip "$T/in.png" -o "$T/x.exr" --colorspace ACEScgg --ocio-config "$cfg"
expect_stderr "^mkmip: usage error: 'ACEScgg' is no colour space or role of .*config.ocio; close: 'ACEScg'"
expect_status 2 mkmip "$T/in.png" -o "$T/x.exr" --colorspace ACEScg
expect_stderr "no OpenColorIO config names it"
expect_status 1 mkmip "$T/in.png" -o "$T/x.exr" --colorspace ACEScg --ocio-config "$T/absent.ocio"
expect_stderr "^mkmip: error: .*absent.ocio: cannot read the OpenColorIO config$"
printf 'ocio_profile_version: 2\nroles: {scene_linear: nowhere}\ncolorspaces: []\n' >"$T/broken.ocio"
expect_status 1 mkmip "$T/in.png" -o "$T/x.exr" --colorspace ACEScg --ocio-config "$T/broken.ocio"
expect_stderr "broken.ocio: not a valid OpenColorIO config"
expect_status 2 mkmip "$T/in.png" -o "$T/x.exr" --colorconvert Raw ACEScg --ocio-config "$cfg"
expect_stderr "a data space and a colour space do not convert"
expect_status 2 mkmip "$T/in.png" -o "$T/x.exr" --colorconvert ACEScg --ocio-config "$cfg"
expect_status 2 mkmip "$T/in.png" -o "$T/x.exr" --colorspace ACEScg --colorconvert ACEScg Raw --ocio-config "$cfg"
expect_status 2 mkmip "$T/in.png" -o "$T/x.exr" --normal-map --colorspace ACEScg --ocio-config "$cfg"
expect_no_file "$T/x.exr"
finish
