#!/usr/bin/env bash
# Degenerate and odd shapes through every image-reading tool: 1x1, 1xN, Nx1, prime sizes, 1 to 4
# channels and 16 channels, every storage type (uint8, uint16, uint32, half, float, double) in
# the formats that hold it. 1-4 channels must work (exit 0, an output that reads back); 16
# channels must work or be refused with one clean line naming the file. 0x0 and deep inputs are
# refused (tests/cli/bad_inputs.sh). Rows go to ../reliability/degenerate_sizes.tsv.
set -uo pipefail
. "$(dirname "$0")/../lib/reliability.sh"
mkdir -p in out

types=(uint8 uint16 uint32 half float double)
inputs=()
i=0
for size in 1x1 1x7 7x1 13x17 2x31; do
  for c in 1 2 3 4 16; do
    t=${types[$((i % 6))]}
    case $t in half) ext=exr ;; uint8 | uint16) ext=$([ $((i % 2)) = 0 ] && echo png || echo tif) ;; *) ext=tif ;; esac
    [ $c = 2 ] && [ $ext = png ] && ext=tif  # keep PNG to grey, RGB, RGBA
    [ $c = 16 ] && [ $ext = png ] && ext=tif
    f=in/${size}x${c}_$t.$ext
    "$H" --generate ${size}x$c --type $t -o "$f" || { echo "FAIL: cannot make $f"; exit 1; }
    inputs+=("$f")
    i=$((i + 1))
  done
done
# Float EXR and uint32 EXR too (the TIFFs above hold those types as well).
"$H" --generate 3x5x4 --type float -o in/3x5x4_float.exr && inputs+=(in/3x5x4_float.exr)
"$H" --generate 5x3x1 --type uint32 -o in/5x3x1_uint32.exr && inputs+=(in/5x3x1_uint32.exr)

status=0
for tool in mkmip mksat mknormal texrender; do
  worked=0
  for f in "${inputs[@]}"; do
    base=$(basename "$f")
    out=out/$tool.${base%.*}.exr
    extra=()
    [ $tool = texrender ] && extra=(--size 24x16)
    rc=0
    timeout -s KILL $((20 * ${PARVO_TIME_SCALE:-1})) "$PARVO_BIN/$tool" "$f" -o "$out" "${extra[@]}" >/dev/null 2>err.txt || rc=$?
    channels=${base#*x*x}; channels=${channels%%_*}
    verdict=ok result=""
    if [ $rc -eq 0 ]; then
      if "$H" --probe "$out" >probe.txt 2>&1; then
        result="output $(cut -d' ' -f2 probe.txt)"
        worked=$((worked + 1))
      else
        verdict="unreadable output"; result=$(cat probe.txt)
      fi
    elif [ $rc -eq 1 ] && [ "$(wc -l <err.txt)" -eq 1 ] && grep -q "^$tool: error: $f: " err.txt; then
      result="refused: $(sed "s|^$tool: error: $f: ||" err.txt)"
      # A 1-4 channel image must work, except the one case OIIO 2.4 reads as zeros (io.cpp).
      [ "$channels" -le 4 ] && ! grep -q "one-row TIFF with 64-bit float samples" err.txt &&
        verdict="refused a 1-4 channel image"
      [ -e "$out" ] && verdict="output left behind"
    else
      verdict="exit status $rc, $(wc -l <err.txt) stderr lines"; result=$(head -2 err.txt | tr '\n' ' ')
    fi
    printf '%s\t%s\t%s\t%s\n' "$tool" "$base" "$verdict" "$result" >>"$table"
    if [ "$verdict" != ok ]; then
      echo "FAIL $tool $f: $verdict: $result"
      status=1
    fi
    rm -f "$out"
  done
  echo "$tool: $worked of ${#inputs[@]} odd shapes and types made an output"
done
exit $status
