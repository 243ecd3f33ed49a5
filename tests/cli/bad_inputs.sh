#!/usr/bin/env bash
# The project's own bad inputs, fed to every image-reading tool that exists (and the test helper):
# truncated PNG/TIFF/EXR/JPEG, zero-length, wrong extension, directory, missing, unreadable,
# headers claiming 1,000,000 x 1,000,000 pixels, 0x0, deep. Each run must end within 10 s with
# exit status 1, exactly one stderr line "TOOL: error: FILE: reason", and no output file.
# Prints one table row per input and tool (docs/reliability.md quotes them).
set -uo pipefail
H=${PARVO_TEST_BIN:?}/parvo-read-check
tmp=${PARVO_TEST_TMP:?}
rm -rf "$tmp" && mkdir -p "$tmp/in" "$tmp/out"
cd "$tmp"
chmod 755 . in

tools=("$H")
for t in mkmip mksat mknormal texrender; do
  [ -x "${PARVO_BIN:-}/$t" ] && tools+=("$PARVO_BIN/$t")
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
import struct, zlib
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
EOF
oiiotool --pattern constant:color=1,1 4x4 2 --chnames Z,A --deepen -o in/deep.exr 2>/dev/null ||
  echo "note: oiiotool cannot write a deep EXR here; deep input skipped"
cases+=(in/empty.png in/png_named.exr in/text.tif in/folder.exr in/missing.exr in/unreadable.png
        in/huge.png in/huge.exr in/zero.png)
[ -f in/deep.exr ] && cases+=(in/deep.exr)

# Root reads anything: the unreadable case runs as nobody.
as_nobody=()
if [ "$(id -u)" -eq 0 ]; then
  if command -v setpriv >/dev/null; then
    as_nobody=(setpriv --reuid=65534 --regid=65534 --clear-groups --)
  else
    echo "note: running as root without setpriv: in/unreadable.png is readable and is skipped"
  fi
fi

status=0
printf '%-12s %-26s %s\n' tool input "result"
for tool in "${tools[@]}"; do
  name=$(basename "$tool")
  for f in "${cases[@]}"; do
    run=(timeout -s KILL 10)
    if [ "$f" = in/unreadable.png ]; then
      [ "$(id -u)" -eq 0 ] && [ ${#as_nobody[@]} -eq 0 ] && continue
      run+=("${as_nobody[@]}")
    fi
    out=out/$name.$(basename "$f").exr
    rc=0
    "${run[@]}" "$tool" "$f" -o "$out" >/dev/null 2>err.txt || rc=$?
    line=$(head -1 err.txt)
    verdict=""
    if [ $rc -eq 137 ]; then verdict="hang"
    elif [ $rc -ne 1 ]; then verdict="exit status $rc"
    elif [ "$(wc -l <err.txt)" -ne 1 ]; then verdict="$(wc -l <err.txt) stderr lines"
    elif [[ "$line" != "$name: error: $f: "?* ]]; then verdict="bad message"
    elif [ -e "$out" ] || compgen -G "out/.*parvo-tmp-*" >/dev/null; then verdict="output left behind"
    fi
    printf '%-12s %-26s %s\n' "$name" "$(basename "$f")" "${line#"$name: error: $f: "}"
    if [ -n "$verdict" ]; then
      echo "  FAIL $name $f: $verdict: $(head -3 err.txt)"
      status=1
    fi
  done
done
exit $status
