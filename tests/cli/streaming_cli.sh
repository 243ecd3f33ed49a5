#!/usr/bin/env bash
# --streaming auto|on|off (bake-noise, bake-marble, mknormal; mksat: streaming_sat.sh): the streamed path writes the
# in-memory path's bytes (OpenEXR; TIFF strips and PNG too from the bakes and mknormal) on odd sizes
# (1x1, 1xN, Nx1, 17x33, several strips), reports which path ran, a small --max-memory makes
# auto stream and pass, one below the streaming set refuses with "streaming needs N MiB", and
# what the streamed path cannot do is a usage error naming the option.
. "$(dirname "$0")/../lib/common.sh"
. "$(dirname "$0")/../lib/streaming.sh"
cd "$T"
# TOOL | resolution | output extension | options
cases=$(cat <<'EOF'
bake-noise|1x1|exr|
bake-noise|1x37|exr|
bake-noise|37x1|exr|
bake-noise|17x33|exr|
bake-noise|4096x70|exr|--pattern fbm --octaves 3
bake-noise|300x200|exr|--compression none -d float
bake-marble|17x33|exr|
bake-marble|2000x100|exr|--compression zips
bake-marble|1x300|exr|-d float
bake-noise|1x1|png|
bake-noise|37x1|png|-d uint16
bake-noise|17x33|png|--compression zip:9
bake-marble|17x33|png|--compression none
bake-marble|3000x120|png|
bake-marble|50000x5|png|-d uint16 --compression huffman
bake-noise|1x1|tif|
bake-noise|37x1|tif|--compression none
bake-noise|1x37|tif|--compression lzw
bake-noise|17x33|tif|-d uint8
bake-noise|300x200|tif|-d float --compression lzw
bake-marble|4096x70|tif|
bake-marble|17x33|tif|-d half --compression none
bake-marble|300x200|tif|-d uint8 --compression zip:6
EOF
)
while IFS='|' read -r tool res ext opts; do
  # shellcheck disable=SC2086
  EXT=$ext both_ways "$tool.$res.$ext$(echo "$opts" | tr -cd 'a-z0-9')" "$tool" -q -r "$res" $opts
done <<<"$cases"

# mknormal: heights of each odd size as float EXR and 8-bit PNG; kernels, wraps, output kinds;
# into OpenEXR, TIFF strips, and PNG where it holds the output (at most 4 channels, its compressions).
# SIZE | outputs | mknormal options
normal_cases=$(cat <<'EOF'
1x1|exr png tif|
1x37|exr tif|--wrap periodic -k gaussian --sigma 3
37x1|exr tif|--wrap mirror
17x33|exr|
17x33|exr png tif|--wrap periodic
300x200|exr tif|-k sobel --output-kind bumpslopes
300x200|exr png tif|-k gaussian --sigma 2 --wrap black -e signed
5x300|exr|--output-kind derivative -e xy --compression zips
EOF
)
while IFS='|' read -r res outs opts; do
  bake-noise -q -r "$res" -d float -o "h.$res.exr" && bake-noise -q -r "$res" -o "h.$res.png" || fail "heights $res"
  for ext in exr png; do
    for out in $outs; do
      # shellcheck disable=SC2086
      EXT=$out both_ways "mknormal.$res.$ext.$(echo "$opts" | tr -cd 'a-z0-9')" mknormal -q "h.$res.$ext" $opts
    done
  done
done <<<"$normal_cases"
# 2048² float heights: 48 MiB in memory; auto under 24 MiB streams; 2 MiB is below the stream.
bake-noise -q -r 2048 -d float -o h2k.exr
capped mknormal h2k.exr 24M 2M
expect_status 2 mknormal h2k.exr -o u.exr --streaming on --fixnan black
expect_stderr "--streaming on.*--fixnan"
expect_status 2 mknormal h2k.exr -o u.jpg --streaming on
expect_stderr "scanline OpenEXR .* or PNG"
expect_no_file u.jpg
expect_status 2 mknormal h2k.exr -o u.tif --streaming on --compression jpeg  # OIIO's writer
expect_stderr "TIFF strips \\(zip, none or lzw\\) or PNG, not 'u.tif'"
expect_no_file u.tif
# An 8-bit normal map PNG of 2048² heights, streamed: the in-memory bytes.
EXT=png both_ways mknormal.2k mknormal -q h2k.exr

# 4096² half: 32 MiB in memory, about 20 MiB streamed. auto under a 26 MiB cap streams, within
# its prediction, and writes what the unconstrained run writes.
expect_status 0 bake-noise -q -r 4096 -o big.off.exr --streaming off
expect_status 0 /usr/bin/time -f %M -o big.kib bake-noise -q -r 4096 -o big.auto.exr --max-memory 26M --report big.json
cmp -s big.auto.exr big.off.exr && ok || fail "auto under --max-memory 26M: different bytes"
[ "$(json big.json 'd["streamed"]')" = True ] && ok || fail "--max-memory 26M should stream"
[ "$(json big.json 'd["working_set_bytes"] <= 26 * 2**20')" = True ] && ok || fail "streamed set over the cap"
peak=$(tail -1 big.kib)
[ "$peak" -lt $((64 * 1024)) ] && ok || fail "streamed 4096² bake peaked at $peak KiB (in memory ~45 MiB)"
# Below the streamed set: refused before any work, naming it; no output.
expect_status 1 bake-noise -q -r 4096 -o small.exr --max-memory 4M
expect_stderr "small.exr: streaming needs [0-9]+ MiB, over the memory cap of 4 MiB"
expect_no_file small.exr
expect_status 1 bake-noise -q -r 4096 -o small.exr --max-memory 4M --streaming off
expect_stderr "needs [0-9]+ MiB, over the memory cap of 4 MiB"
expect_no_file small.exr

# What the streamed path lacks: usage errors (exit 2) naming it, nothing written.
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n' >tri.obj
expect_status 2 bake-noise -r 16 -o u.exr --streaming on --mesh tri.obj
expect_stderr "--streaming on.*--mesh"
expect_status 2 bake-noise -r 16 -o u.exr --streaming on --box-level 1 -d float
expect_stderr "--streaming on.*--box-level"
expect_status 2 bake-noise -r 8x8x8 -o u.vdb --streaming on
expect_stderr "--streaming on.*volume"
expect_status 2 bake-noise -r 16 -o u.jpg --streaming on
expect_stderr "scanline OpenEXR .* or PNG"
expect_status 2 bake-noise -r 16 -o u.exr --streaming maybe
expect_stderr "auto, on, off"
expect_no_file u.exr
expect_no_file u.jpg
finish
