# mkmip --streaming: the streamed path writes the in-memory path's bytes for the options it
# takes, --max-memory chooses it on a small file, and what needs the whole image is refused.
. "$(dirname "$0")/../lib/common.sh"

oiiotool --pattern checker:width=8:height=8 517x300 3 -d uint8 --addc 0.1 -o "$T/rgb.png"
oiiotool --pattern fill:topleft=0,0,0,1:topright=1,0,0,0.5:bottomleft=0,1,0,0:bottomright=0,0,1,1 301x77 4 \
  -d uint8 -o "$T/rgba.png"
oiiotool --pattern noise:type=uniform:min=0:max=4 190x260 3 -d half -o "$T/hdr.exr"
oiiotool --pattern noise:type=uniform 333x129 1 -d float -tile 64 64 -o "$T/grey.tif"

# Same bytes, streamed and in memory: filters, wraps, rounding, types, compression, tiles, colour
# (narrow: in memory, the TIFF writer narrows the float level 0 to half tile by tile).
while IFS='|' read -r name input args; do
  [ -z "$name" ] && continue
  expect_status 0 mkmip "$T/$input" -o "$T/$name.mem.tx" --streaming off $args
  expect_status 0 mkmip "$T/$input" -o "$T/$name.str.tx" --streaming on --report "$T/$name.json" $args
  cmp -s "$T/$name.mem.tx" "$T/$name.str.tx" && ok || fail "$name: streamed bytes differ"
  python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['streamed'] is True and r['working_set_bytes'] > 0" \
    "$T/$name.json" && ok || fail "$name: report lacks streamed/working_set_bytes"
done <<'CASES'
box|rgb.png|
lanczos|rgb.png|--filter lanczos3 --wrap periodic
mitchell|rgba.png|--filter mitchell --wrap mirror,black --round up --tile 32x16
srgb|rgba.png|--colorspace srgb --filter kaiser
float|rgb.png|-d float --compression none
half|hdr.exr|--filter gaussian --coarsest 3
halfd|hdr.exr|-d half --filter triangle --compression zip:6
grey|grey.tif|--filter bspline --wrap clamp,periodic -d uint16
narrow|grey.tif|-d half --filter lanczos3
CASES
# Integer inputs into TIFF are read once (the hints measured on the build's bands, level 0's
# directory after its tiles): odd sizes, 8/16/32-bit, constant images (oiio:ConstantColor as in
# memory), .tif outputs; float inputs keep the first pass. NAME | INPUT (oiiotool) | mkmip args
while IFS='|' read -r name make args; do
  [ -z "$name" ] && continue
  # shellcheck disable=SC2086
  oiiotool $make -o "$T/$name.in.tif" || fail "$name: input"
  for ext in tx tif; do
    expect_status 0 mkmip "$T/$name.in.tif" -o "$T/$name.mem.$ext" --streaming off $args
    expect_status 0 mkmip "$T/$name.in.tif" -o "$T/$name.str.$ext" --streaming on --report "$T/$name.json" $args
    cmp -s "$T/$name.mem.$ext" "$T/$name.str.$ext" && ok || fail "$name.$ext: one-pass streamed bytes differ"
  done
  oiiotool --info -v "$T/$name.str.tx" >"$T/$name.info" 2>&1 && ok || fail "$name: OIIO cannot read the streamed file"
  case $name in
    const*) grep -q 'oiio:ConstantColor' "$T/$name.info" && ok || fail "$name: no oiio:ConstantColor" ;;
    *) grep -q 'oiio:ConstantColor' "$T/$name.info" && fail "$name: oiio:ConstantColor on a varying image" || ok ;;
  esac
  grep -q 'oiio:AverageColor' "$T/$name.info" && grep -q 'oiio:SHA-1' "$T/$name.info" && ok || fail "$name: hints missing"
done <<'CASES'
const1x1|--pattern constant:color=0.2,0.4,0.6 1x1 3 -d uint8|
const16|--pattern constant:color=0.25,0.5 300x300 2 -d uint16|--filter lanczos3
constsrgb|--pattern constant:color=0.7,0.1,0.3,1 64x1 4 -d uint8|--colorspace srgb
tall|--pattern noise:type=uniform 1x700 1 -d uint16|--wrap periodic
wide|--pattern noise:type=uniform 700x1 3 -d uint8|--round up
odd32|--pattern noise:type=uniform 257x519 3 -d uint32|--tile 32x16
CASES
# A cut .tx (inside level 0's tiles, before its directory) is refused by both readers.
head -c 20000 "$T/odd32.str.tx" >"$T/short.tx"
expect_status 1 mkmip "$T/short.tx" -o "$T/short.out.tx"
expect_stderr "short.tx: "
expect_no_file "$T/short.out.tx"
oiiotool --info "$T/short.tx" >/dev/null 2>&1 && fail "OIIO read the cut .tx" || ok

while IFS='|' read -r name input args; do  # the same into OpenEXR MIP files
  [ -z "$name" ] && continue
  expect_status 0 mkmip "$T/$input" -o "$T/$name.mem.exr" --streaming off $args
  expect_status 0 mkmip "$T/$input" -o "$T/$name.str.exr" --streaming on $args
  cmp -s "$T/$name.mem.exr" "$T/$name.str.exr" && ok || fail "$name: streamed OpenEXR bytes differ"
done <<'CASES'
ebox|hdr.exr|
elanczos|hdr.exr|--filter lanczos3 --wrap periodic,mirror --round up --tile 32x16 --compression zips
e8|rgba.png|--colorspace srgb --compression none
efloat|grey.tif|-d float --filter mitchell
CASES

# Magnitudes near float's range (up to 3.4e38), which the in-memory build filters in double
# (float sums would overflow): streamed, the same bytes, into .exr and .tx.
oiiotool --pattern noise:type=uniform:min=-1:max=1 61x37 3 -d float --mulc 3.4e38 -o "$T/wide.exr"
while IFS='|' read -r name ext args; do
  [ -z "$name" ] && continue
  expect_status 0 mkmip "$T/wide.exr" -o "$T/$name.mem.$ext" --streaming off $args
  expect_status 0 mkmip "$T/wide.exr" -o "$T/$name.str.$ext" --streaming on $args
  cmp -s "$T/$name.mem.$ext" "$T/$name.str.$ext" && ok || fail "$name: streamed bytes of 3.4e38 values differ"
done <<'CASES'
wide|exr|
widel|exr|--filter lanczos3 --wrap periodic --round up
widem|tx|--filter mitchell
wideh|tx|-d half --filter gaussian --wrap mirror
CASES
# Non-finite input: refused in the in-memory words (count, first place past pass 1's first band).
oiiotool --pattern constant:color=0.5,0.5,0.5 40x300 3 -d float --fill:color=nan,nan,nan 1x1+3+290 \
  --fill:color=inf,0,0 2x1+7+299 -o "$T/nan.exr"
expect_status 1 mkmip "$T/nan.exr" -o "$T/nan.tx" --streaming off
cp "$T/stderr" "$T/nan.mem"
expect_status 1 mkmip "$T/nan.exr" -o "$T/nan.tx" --streaming on
expect_stderr "5 non-finite values \(first at x=3, y=290, channel R\)"
cmp -s "$T/stderr" "$T/nan.mem" && ok || fail "streamed refusal differs: $(cat "$T/stderr") vs $(cat "$T/nan.mem")"
expect_no_file "$T/nan.tx"

# --max-memory between the streamed and the in-memory working set (as the reports predict them):
# streamed, same bytes; by default a small file stays in memory.
oiiotool --pattern checker:width=16:height=16 512x3000 3 -d uint8 -o "$T/tall.png"
expect_status 0 mkmip "$T/tall.png" -o "$T/auto.tx" --report "$T/auto.json"
expect_status 0 mkmip "$T/tall.png" -o "$T/on.tx" --streaming on --report "$T/on.json"
cap=$(python3 -c "import json,sys; a, b = (json.load(open(f)) for f in sys.argv[1:]); \
assert a['streamed'] is False and b['streamed'] is True; m, s = a['working_set_bytes'], b['working_set_bytes']; \
assert s < m / 2, (s, m); print((s + m) // 2 // 1024)" "$T/auto.json" "$T/on.json") && ok || fail "working sets: $cap"
expect_status 0 mkmip "$T/tall.png" -o "$T/cap.tx" --max-memory "${cap}K" --report "$T/cap.json"
cmp -s "$T/auto.tx" "$T/cap.tx" && ok || fail "--max-memory streamed file differs"
python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['streamed'] is True" "$T/cap.json" && ok || fail "--max-memory ${cap}K did not stream"
# Even streaming over the cap: refused with both sizes, no output.
expect_status 1 mkmip "$T/rgb.png" -o "$T/tiny.tx" --max-memory 64K
expect_stderr "streaming needs [0-9]+ MiB, over the memory cap of 0 MiB"
expect_no_file "$T/tiny.tx"

# What the streamed path does not hold is a usage error with --streaming on, before any output.
while IFS='|' read -r args words; do
  [ -z "$args" ] && continue
  expect_status 2 mkmip "$T/rgb.png" -o "$T/no.tx" --streaming on $args
  expect_stderr "$words"
done <<'CASES'
--sharpen 0.5|sharpening
--highlight-compression|highlight compression
--fixnan box3|repair of non-finite values
--detect constant|constant, opaque or monochrome detection
--layout rip|the rip layout
--compression lzw|LZW compression
--latlong|a lat-long map
--region 0,0,0.5,0.5|a region
CASES
oiiotool --pattern checker 64x64 3 -d uint8 -o "$T/udim.1001.png"
expect_status 2 mkmip "$T/udim.<UDIM>.png" -o "$T/udim.<UDIM>.tx" --udim-seams --streaming on
expect_stderr "--udim-seams"
expect_status 2 mkmip "$T/rgb.png" -o "$T/no.exr" --streaming on --compression piz
expect_stderr "OpenEXR compression other than zip, zips or none"
expect_status 2 mkmip "$T/rgb.png" -o "$T/no.exr" --streaming on --coarsest 2
expect_stderr "stopping before 1x1|every level down to 1x1"
expect_no_file "$T/no.exr"
expect_no_file "$T/no.tx"
expect_status 2 mkmip "$T/rgb.png" -o "$T/no.tx" --streaming sometimes
# --streaming off keeps the in-memory path whatever the cap says (then the reader's own cap).
expect_status 0 mkmip "$T/tall.png" -o "$T/off.tx" --streaming off --max-memory "${cap}K" --report "$T/off.json"
python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['streamed'] is False" "$T/off.json" && ok || fail "--streaming off streamed"
# A file cut short fails with one error line and leaves no output, temporary or spool.
head -c "$(( $(stat -c %s "$T/tall.png") / 2 ))" "$T/tall.png" > "$T/cut.png"
expect_status 1 mkmip "$T/cut.png" -o "$T/cut.tx" --streaming on
expect_stderr "cut.png"
expect_no_file "$T/cut.tx"
[ -z "$(ls "$T" | grep -E 'cut\.tx.+')" ] && ok || fail "temporaries left: $(ls "$T" | grep cut)"
# A whole zlib stream with half the rows fails in the streamed decode, naming the file once.
python3 - "$T/short.png" <<'PY'
import struct, sys, zlib
def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))
rows = zlib.compress(b"".join(b"\0" + bytes(64 * 3) for _ in range(32)))
open(sys.argv[1], "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 64, 64, 8, 2, 0, 0, 0)) +
                              chunk(b"IDAT", rows) + chunk(b"IEND", b""))
PY
expect_status 1 mkmip "$T/short.png" -o "$T/short.tx" --streaming on
expect_stderr "^mkmip: error: [^ ]*short\.png: corrupt PNG data \(the zlib stream ends early\)$"
[ "$(grep -o "short\.png" "$T/stderr" | wc -l)" = 1 ] && ok || fail "the file named more than once: $(cat "$T/stderr")"
finish
