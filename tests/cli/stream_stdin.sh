# Standard input and named pipes stream too (issue 19): the stream is copied once to an unlinked
# file in $TMPDIR, and every pass reads that copy in bands (a probe, the pixels, periodic rows'
# second pass, mkmip's two passes). Streamed from a pipe gives the bytes streamed from the file; a damaged or cut
# stream is one error and no output; no copy is left behind.
. "$(dirname "$0")/../lib/common.sh"
cd "$T" || exit 1
export TMPDIR=$T/tmp
mkdir -p "$TMPDIR"
bake-noise -q -r 300x200 -d uint16 -o h.tif
bake-noise -q -r 300x200 -d half -o h.exr
bake-noise -q -r 300x200 -d uint8 -o h.png

# TOOL-AND-OPTIONS | INPUT: each run from the file, from standard input and from a FIFO.
cases=$(cat <<'EOF'
mknormal --wrap clamp|h.tif
mknormal --wrap periodic|h.tif
mknormal --wrap periodic|h.exr
mknormal --wrap mirror|h.png
mksat|h.tif
mksat|h.exr
mkmip|h.png
mkmip --filter lanczos3|h.exr
EOF
)
while IFS='|' read -r cmd src; do
  name=$(echo "$cmd $src" | tr -cd 'a-z0-9')
  # shellcheck disable=SC2086
  expect_status 0 $cmd -q --streaming on "$src" -o "$name.file.exr"
  # shellcheck disable=SC2086
  $cmd -q --streaming on - -o "$name.pipe.exr" --report "$name.json" <"$src" 2>"$T/stderr" && ok ||
    fail "$cmd from stdin: $(head -c 300 "$T/stderr")"
  rm -f fifo && mkfifo fifo && { cat "$src" >fifo & }
  # shellcheck disable=SC2086
  expect_status 0 $cmd -q --streaming on fifo -o "$name.fifo.exr"
  wait
  cmp -s "$name.file.exr" "$name.pipe.exr" && cmp -s "$name.file.exr" "$name.fifo.exr" && ok ||
    fail "$cmd $src: a pipe streams other bytes than the file"
  grep -q '"streamed": *true' "$name.json" && ok || fail "$cmd $src from stdin: not streamed"
done <<<"$cases"

# auto streams a pipe when the image is over the cap, as it does a file (2048²: about 40 MiB in
# memory, under 16 streamed).
bake-noise -q -r 2048 -d uint16 -o big.tif
mknormal -q --max-memory 24M - -o auto.exr --report auto.json <big.tif && ok || fail "auto from stdin"
grep -q '"streamed": *true' auto.json && ok || fail "auto from stdin under 24M: not streamed"

# Damaged or cut streams: one error naming <stdin>, no output; a missing TMPDIR is an error too.
head -c 3000 h.exr >cut.exr
expect_status 1 mknormal --streaming on - -o cut.out.exr <cut.exr
expect_stderr "^mknormal: error: <stdin>: "
expect_no_file cut.out.exr
printf 'not an image' >junk.bin
expect_status 1 mksat --streaming on - -o junk.out.exr <junk.bin
expect_stderr "<stdin>: not an image"
expect_no_file junk.out.exr
TMPDIR=$T/missing expect_status 1 mknormal --streaming on - -o nodir.exr <h.tif
expect_stderr "missing: cannot create a temporary file"
expect_no_file nodir.exr
[ -z "$(ls -A "$TMPDIR")" ] && ok || fail "copies left in TMPDIR: $(ls -A "$TMPDIR")"
finish
