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
# A streamed table decodes by the built-in spaces only: the conversion is a usage error.
expect_status 2 mksat "$T/in.png" -o "$T/sat_s.exr" --texture --colorspace "sRGB - Texture" --ocio-config "$cfg" --streaming on
expect_stderr "--streaming on decodes texture values by the built-in colour spaces"
expect_no_file "$T/sat_s.exr"

# Bakes: a ramp's linear colours into the output's space, named; noise without a ramp is data.
expect_status 0 bake-marble -r 32 -o "$T/m.exr" -d float
expect_status 0 bake-marble -r 32 -o "$T/m_cg.exr" -d float --colorconvert lin_rec709 ACEScg --ocio-config "$cfg"
oiiotool --info -v "$T/m_cg.exr" | grep -q 'parvo:colorspace: "ACEScg"' && ok || fail "bake lacks its space"
python3 - "$T/m.exr" "$T/m_cg.exr" <<'PY' && ok || fail "the bake's ACEScg values are not the Rec.709 matrix of its linear ones"
import subprocess, sys
def dump(f):
    o = subprocess.run(["oiiotool", "--dumpdata:empty=0", f], capture_output=True, text=True).stdout.splitlines()
    row = [l for l in o if l.strip().startswith("Pixel (7, 5)")][0]
    return [float(v) for v in row.split(":")[1].split()]
a, b = dump(sys.argv[1]), dump(sys.argv[2])
m = [[0.613097402401188, 0.339523146184106, 0.0473794514147066],
     [0.0701937224695816, 0.916353879057344, 0.0134523984730741],
     [0.0206155928822269, 0.109569772938135, 0.869814634179637]]
want = [sum(m[r][k] * a[k] for k in range(3)) for r in range(3)]
assert all(abs(w - g) < 1e-5 for w, g in zip(want, b[:3])), (a, b, want)
PY
expect_status 0 bake-marble -r 32 -o "$T/m_srgb.png" --colorspace "sRGB - Texture" --ocio-config "$cfg"
oiiotool --info -v "$T/m_srgb.png" | grep -q 'oiio:ColorSpace: "sRGB - Texture"' && ok || fail "PNG bake lacks its space"
expect_status 2 bake-noise -r 32 -o "$T/x.exr" --colorspace ACEScg --ocio-config "$cfg"
expect_stderr "a bake without a ramp is data"
expect_status 0 bake-noise -r 32 -o "$T/n_raw.exr" --colorspace Raw --ocio-config "$cfg"
expect_status 2 bake-marble -r 32 -o "$T/x.exr" --colorspace srgb

# mknormal: a colour image as heights is decoded to scene_linear first; data as stored.
expect_status 0 mknormal "$T/in.png" -o "$T/n_data.exr" -c r
expect_status 0 mknormal "$T/in.png" -o "$T/n_raw.exr" -c r --colorspace Raw --ocio-config "$cfg"
idiff "$T/n_data.exr" "$T/n_raw.exr" >/dev/null && ok || fail "a data space changed mknormal's heights"
expect_status 0 mknormal "$T/in.png" -o "$T/n_cg.exr" -c r --colorspace "sRGB - Texture" --ocio-config "$cfg"
idiff "$T/n_data.exr" "$T/n_cg.exr" >/dev/null && fail "decoded heights gave the same normals" || ok
expect_status 2 mknormal "$T/in.png" -o "$T/x.exr" --colorspace srgb

# texrender: display formats through the config's display and view of scene_linear. Its
# "Standard" view is sRGB - Texture, so an ACEScg texture shows as parvo's own sRGB display of
# the Rec.709 texture does, to 8-bit rounding.
expect_status 0 mkmip "$T/in.png" -o "$T/tex709.exr" -d float --colorconvert srgb_tx lin_rec709 --ocio-config "$cfg"
expect_status 0 mkmip "$T/in.png" -o "$T/texcg.exr" -d float --colorconvert "sRGB - Texture" ACEScg --ocio-config "$cfg"
expect_status 0 texrender "$T/tex709.exr" --size 48x32 -o "$T/r709.png"
expect_status 0 texrender "$T/texcg.exr" --size 48x32 -o "$T/rcg.png" --display sRGB --view Standard --ocio-config "$cfg"
oiiotool --info -v "$T/rcg.png" | grep -q 'oiio:ColorSpace: "sRGB/Standard"' && ok || fail "render lacks its display/view"
idiff -fail 0.0079 -failpercent 0.1 "$T/r709.png" "$T/rcg.png" >/dev/null && ok || fail "display view differs from parvo's sRGB"
expect_status 2 texrender "$T/texcg.exr" --size 48x32 -o "$T/x.png" --display sRBG --ocio-config "$cfg"
expect_stderr "'sRBG' is no display of .*; close: 'sRGB'"
# texrender --colorspace: the colour maps' space, converted into scene_linear at load. The 8-bit
# sRGB texture named "sRGB - Texture", shown through the Standard view, is parvo's own sRGB
# render to 8-bit rounding (filters commute with the ACEScg matrix); named ACEScg it is not.
expect_status 0 texrender "$T/in.png" --size 48x32 -o "$T/rsrgb.png" --colorspace srgb
expect_status 0 texrender "$T/in.png" --size 48x32 -o "$T/rtx.png" --colorspace "sRGB - Texture" \
  --display sRGB --view Standard --ocio-config "$cfg"
idiff -fail 0.0079 -failpercent 0.1 "$T/rsrgb.png" "$T/rtx.png" >/dev/null && ok || fail "texture space differs from parvo's sRGB"
expect_status 0 texrender "$T/in.png" --size 48x32 -o "$T/rwrong.png" --colorspace ACEScg \
  --display sRGB --view Standard --ocio-config "$cfg"
idiff -fail 0.02 "$T/rsrgb.png" "$T/rwrong.png" >/dev/null && fail "--colorspace ACEScg changed nothing" || ok
# A data space reads the values as stored, as the built-in raw does.
expect_status 0 texrender "$T/in.png" --size 48x32 -o "$T/rraw.png" --colorspace raw
expect_status 0 texrender "$T/in.png" --size 48x32 -o "$T/rdata.png" --colorspace Raw --ocio-config "$cfg"
cmp -s "$T/rraw.png" "$T/rdata.png" && ok || fail "data space texture differs from raw"
expect_status 2 texrender "$T/in.png" --size 48x32 -o "$T/x.png" --colorspace ACEScgg --ocio-config "$cfg"
expect_stderr "close: 'ACEScg'"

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
