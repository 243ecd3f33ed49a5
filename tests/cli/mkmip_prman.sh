# mkmip --prman / --prman-metadata and parvo-maketx's: the tags read back through OIIO (tile
# size by type, separate planes in TIFF, PixarTextureFormat, no Exif directory), the same as
# maketx writes for the same command line where it is installed, and the refusals.
. "$(dirname "$0")/../lib/common.sh"
cd "$T"
oiiotool --pattern noise 96x64 3 -d uint8 -o rgb.png  # sRGB: an Exif ColorSpace unless told not to
oiiotool rgb.png -d half -o rgb.exr
oiiotool rgb.png -d uint16 -o rgb16.png

# tags FILE: the fields --prman decides, one per line, as OIIO reads them.
tags() {
  oiiotool --info -v "$1" | awk -F': ' '
    /tile size:/ {print "tile=" $2} /planarconfig:/ {print "planar=" $2}
    /PixarTextureFormat:/ {print "pixar=" $2} /Exif:ColorSpace:/ {print "exif=" $2}
    /textureformat:/ {print "format=" $2}' | tr -d ' "' | sort
}
want() {  # want FILE LINE...: tags FILE are exactly these
  local f=$1; shift
  local got; got=$(tags "$f" | tr '\n' ' ')
  local exp; exp=$(printf '%s\n' "$@" | sort | tr '\n' ' ')
  [ "$got" = "$exp" ] && ok || fail "$f: tags '$got', want '$exp'"
}
mkmip -q rgb.png -o plain.tx
want plain.tx exif=1 format=PlainTexture planar=contig tile=64x64
mkmip -q rgb.png -o meta.tx --prman-metadata
want meta.tx format=PlainTexture planar=contig tile=64x64  # PixarTextureFormat has no TIFF tag
mkmip -q rgb.png -o p8.tx --prman --report p8.json
want p8.tx format=PlainTexture planar=separate tile=64x64
mkmip -q rgb.png -o pf.tx --prman -d float
want pf.tx format=PlainTexture planar=separate tile=32x32
mkmip -q rgb.exr -o ph.tx --prman
want ph.tx format=PlainTexture planar=separate tile=32x32
mkmip -q rgb.exr -o ph.exr --prman
want ph.exr format=PlainTexture pixar=PlainTexture tile=32x32
mkmip -q rgb16.png -o p16.exr --prman
want p16.exr format=PlainTexture pixar=PlainTexture tile=64x32
mkmip -q rgb.exr -o env.exr --prman --latlong
want env.exr format=LatLongEnvironment pixar=LatLongEnvironment tile=32x32
python3 - p8.json <<'PY' && ok || fail "report settings.prman"
import json, sys
p = json.load(open(sys.argv[1]))["settings"]["prman"]
assert p == {"tile": [64, 64], "planar": "separate", "metadata": True}, p
PY
# Separate planes hold the same texels as contiguous ones.
mkmip -q rgb.png -o c8.tx --tile 64
if command -v idiff >/dev/null; then idiff -a c8.tx p8.tx >/dev/null && ok || fail "planar levels differ"; fi

expect_status 2 mkmip rgb16.png -o bad.tx --prman
expect_stderr "signed"
expect_status 2 mkmip rgb.png -o bad.tx --prman -d uint16
expect_stderr "signed"
expect_status 2 mkmip rgb.png -o bad.tx --prman --tile 16
expect_stderr "tile"
expect_status 2 mkmip rgb.png -o 'bad%d.tx' --prman
expect_status 2 parvo-maketx rgb.png -o bad.tx --prman --oiio
expect_stderr "mutually exclusive"
expect_no_file bad.tx

# What maketx writes for the same command lines (its fovcot, DateTime and Software aside).
if command -v maketx >/dev/null; then
  while IFS='|' read -r args in ext; do
    # shellcheck disable=SC2086
    maketx $args "$in" -o "m.$ext" >/dev/null 2>&1 || { fail "maketx $args $in"; continue; }
    # shellcheck disable=SC2086
    expect_status 0 parvo-maketx $args "$in" -o "p.$ext"
    [ "$(tags "m.$ext")" = "$(tags "p.$ext")" ] && ok ||
      fail "$args $in .$ext: maketx $(tags "m.$ext" | tr '\n' ' ') parvo-maketx $(tags "p.$ext" | tr '\n' ' ')"
  done <<'LINES'
--prman|rgb.png|tx
--prman|rgb.exr|tx
--prman|rgb.png|exr
--prman -d float|rgb.png|tx
--prman --tile 16 16|rgb.png|tx
--prman-metadata|rgb.png|tx
--prman-metadata|rgb.exr|exr
LINES
fi
finish
