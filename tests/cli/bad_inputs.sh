#!/usr/bin/env bash
# The project's own bad inputs, generated here, fed to every tool that reads files: truncated and
# bit-flipped PNG/TIFF/EXR/JPEG, zero-length, wrong extension, directory, missing, unreadable,
# headers claiming 1,000,000 x 1,000,000 pixels, 0x0, deep; bake-noise/bake-marble get broken
# OBJ meshes (--mesh). Each run must end within 10 s with exit status 1, exactly one stderr line
# "TOOL: error: FILE: reason", and no output file or temporary. A bit flip the format cannot
# detect (pixel data without a checksum) may instead give exit 0 and a whole output.
# Writes one row per tool and input to ../reliability/bad_inputs.tsv (docs/reliability.md).
# Exit 77 (skipped) when all ran cleanly but a case could not be made here (see "SKIPPED (part)").
set -uo pipefail
. "$(dirname "$0")/../lib/reliability.sh"
mkdir -p in out
chmod 755 . in out

readers=(mkmip mksat mknormal texrender)
for t in "${readers[@]}" bake-noise bake-marble; do
  [ -x "$PARVO_BIN/$t" ] || { echo "FAIL: $PARVO_BIN/$t missing"; exit 1; }
done

# Good files to damage, made by parvo itself.
"$H" --generate 61x37x3 --type uint8 -o in/good.png
"$H" --generate 61x37x3 --type uint8 -o in/good.jpg
"$H" --generate 61x37x3 --type uint16 --compression lzw -o in/good.tif
"$H" --generate 61x37x4 --type half -o in/good.exr
cases=()
for ext in png jpg tif exr; do
  size=$(stat -c %s in/good.$ext)
  for cut in 9 $((size / 2)) $((size - 3)); do
    head -c $cut in/good.$ext >in/cut${cut}_of_$size.$ext
    cases+=("in/cut${cut}_of_$size.$ext")
  done
done
: >in/empty.png
cp in/good.png in/png_named.exr
printf 'not an image\n' >in/text.tif
mkdir -p in/folder.exr
cp in/good.png in/unreadable.png && chmod 000 in/unreadable.png
python3 - <<'EOF'
import random, struct, zlib
png = bytearray(open("in/good.png", "rb").read())
def ihdr(w, h):
    b = bytearray(png)
    b[16:24] = struct.pack(">II", w, h)
    b[29:33] = struct.pack(">I", zlib.crc32(bytes(b[12:29])) & 0xffffffff)
    return b
open("in/huge.png", "wb").write(ihdr(1000000, 1000000))
open("in/zero.png", "wb").write(ihdr(0, 0))
exr = bytearray(open("in/good.exr", "rb").read())
at = exr.find(b"dataWindow\0box2i\0") + len(b"dataWindow\0box2i\0") + 4
exr[at:at + 16] = struct.pack("<iiii", 0, 0, 999999, 999999)
open("in/huge.exr", "wb").write(exr)
# Bit flips: 4 files per format, 1-4 flipped bits each, past the first 8 bytes (the magic).
rng = random.Random(8)
for ext in ("png", "jpg", "tif", "exr"):
    good = open("in/good." + ext, "rb").read()
    for k in range(4):
        b = bytearray(good)
        for _ in range(rng.randint(1, 4)):
            b[rng.randrange(8, len(b))] ^= 1 << rng.randrange(8)
        open("in/flip%d.%s" % (k, ext), "wb").write(b)
EOF
for ext in png jpg tif exr; do for k in 0 1 2 3; do cases+=(in/flip$k.$ext); done; done
cases+=(in/empty.png in/png_named.exr in/text.tif in/folder.exr in/missing.exr in/unreadable.png
        in/huge.png in/huge.exr in/zero.png)
skipped_part=0
if oiiotool --pattern constant:color=1,1 4x4 2 --chnames Z,A --deepen -o in/deep.exr 2>/dev/null && [ -f in/deep.exr ]; then
  cases+=(in/deep.exr)
else
  echo "SKIPPED (part): oiiotool cannot write a deep EXR here: no deep input"
  skipped_part=1
fi

# Broken meshes for bake-*: no faces, faces without UVs, indices out of range, binary noise,
# a truncated line, an empty file, a directory, a missing file.
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n' >in/nofaces.obj
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' >in/nouv.obj
printf 'v 0 0 0\nvt 0 0\nf 1/1 7/9 99/2\n' >in/badindex.obj
head -c 300 in/good.png >in/binary.obj
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/' >in/truncated.obj
: >in/empty.obj
mkdir -p in/folder.obj
meshes=(in/nofaces.obj in/nouv.obj in/badindex.obj in/binary.obj in/truncated.obj in/empty.obj
        in/folder.obj in/missing.obj in/unreadable.png)

# Root reads anything: the unreadable case runs as nobody, or is skipped visibly.
as_nobody=()
skip_unreadable=0
if [ "$(id -u)" -eq 0 ]; then
  if command -v setpriv >/dev/null && setpriv --reuid=65534 --regid=65534 --clear-groups -- test -x "$PARVO_BIN/mkmip"; then
    as_nobody=(setpriv --reuid=65534 --regid=65534 --clear-groups --)
  else
    echo "SKIPPED (part): running as root and cannot run as nobody: in/unreadable.png would be readable"
    skip_unreadable=1
    skipped_part=1
  fi
fi

status=0
# run TOOL INPUT ARGS...: one run and its verdict; a row in the table.
run() {
  local name=$1 f=$2 rc=0 line verdict="" out
  shift 2
  local cmd=(timeout -s KILL $((10 * ${PARVO_TIME_SCALE:-1})))
  if [ "$f" = in/unreadable.png ]; then
    [ $skip_unreadable = 1 ] && return
    cmd+=("${as_nobody[@]}")
  fi
  out=out/$name.$(basename "$f").exr
  [ "$name" = mknormal ] || [ "${name#bake}" != "$name" ] && out=out/$name.$(basename "$f").png
  "${cmd[@]}" "$PARVO_BIN/$name" "$@" -o "$out" >/dev/null 2>err.txt || rc=$?
  line=$(head -1 err.txt)
  local flip=0
  [[ $f == in/flip* ]] && flip=1
  if [ $rc -eq 137 ]; then verdict="hang"
  elif [ $rc -eq 0 ] && [ $flip = 1 ] && [ -s "$out" ] && "$H" --probe "$out" >/dev/null 2>&1; then
    line="read as an image (the flip hit unchecked pixel data): whole output"
    rm -f "$out"
  elif [ $rc -ne 1 ]; then verdict="exit status $rc"
  elif [ "$(wc -l <err.txt)" -ne 1 ]; then verdict="$(wc -l <err.txt) stderr lines"
  elif [[ "$line" != "$name: error: $f: "?* ]]; then verdict="bad message"
  fi
  if [ -e "$out" ] || compgen -G "out/.*parvo-tmp-*" >/dev/null; then verdict="output left behind"; fi
  local reason=${line#"$name: error: $f: "}
  printf '%s\t%s\t%s\t%s\n' "$name" "$(basename "$f")" "${verdict:-ok}" "$reason" >>"$table"
  printf '%-12s %-22s %s\n' "$name" "$(basename "$f")" "$reason"
  if [ -n "$verdict" ]; then
    echo "  FAIL $name $f: $verdict: $(head -3 err.txt)"
    status=1
  fi
  rm -f "$out"
}

printf '%-12s %-22s %s\n' tool input "result"
for name in "${readers[@]}"; do
  for f in "${cases[@]}"; do run "$name" "$f" "$f"; done
done
for name in bake-noise bake-marble; do
  for f in "${meshes[@]}"; do run "$name" "$f" --mesh "$f" -r 16; done
done
rows=$(wc -l <"$table")
bad=$(awk -F'\t' '$3 != "ok"' "$table" | wc -l)
echo "bad_inputs: $rows runs, $bad failed"
if [ $status = 0 ] && [ $skipped_part = 1 ]; then
  echo "bad_inputs: the runs passed, but not every case could be made here (SKIPPED (part) above)"
  exit 77
fi
exit $status
