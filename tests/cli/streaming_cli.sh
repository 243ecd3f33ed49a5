#!/usr/bin/env bash
# --streaming auto|on|off (bake-noise, bake-marble, mknormal, mksat): the streamed path writes the
# in-memory path's bytes (OpenEXR; TIFF strips and PNG too from the bakes and mknormal) on odd sizes
# (1x1, 1xN, Nx1, 17x33, several strips), reports which path ran, a small --max-memory makes
# auto stream and pass, one below the streaming set refuses with "streaming needs N MiB", and
# what the streamed path cannot do is a usage error naming the option.
. "$(dirname "$0")/../lib/common.sh"
cd "$T"
json() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2], {}, {'d': d}))" "$1" "$2"; }

# both_ways NAME CMD...: CMD --streaming on and off (-o NAME.MODE.EXT, --report NAME.MODE.json;
# EXT is $EXT, exr by default) write the same bytes, and the reports say which path ran and
# what it predicted.
both_ways() {
  local name=$1 mode ext=${EXT:-exr}
  shift
  for mode in on off; do
    expect_status 0 "$@" --streaming "$mode" -o "$name.$mode.$ext" --report "$name.$mode.json"
  done
  cmp -s "$name.on.$ext" "$name.off.$ext" && ok || fail "$* (.$ext): streamed and in-memory files differ"
  [ "$(json "$name.on.json" 'd["streamed"]')" = True ] && ok || fail "$name: --streaming on did not stream"
  [ "$(json "$name.off.json" 'd["streamed"]')" = False ] && ok || fail "$name: --streaming off streamed"
  [ "$(json "$name.on.json" 'd["working_set_bytes"] > 0')" = True ] && ok || fail "$name: no working set"
}

# capped TOOL INPUT FITS BELOW: under --max-memory FITS (below the in-memory set) auto streams
# and writes the in-memory bytes; under BELOW (below the streaming set) it refuses, naming
# that set ("streaming needs N MiB"; the reader's own check says "streaming WxH with C
# channels needs"), and writes nothing.
capped() {
  local tool=$1 in=$2 fits=$3 below=$4
  expect_status 0 "$tool" -q "$in" -o "$in.off.exr" --streaming off
  expect_status 0 "$tool" -q "$in" -o "$in.auto.exr" --max-memory "$fits" --report "$in.json"
  cmp -s "$in.auto.exr" "$in.off.exr" && ok || fail "$tool auto under --max-memory $fits: different bytes"
  [ "$(json "$in.json" 'd["streamed"]')" = True ] && ok || fail "$tool --max-memory $fits should stream"
  expect_status 1 "$tool" -q "$in" -o "$in.small.exr" --max-memory "$below"
  expect_stderr "$in: streaming( [0-9x]+ with [0-9] channels)? needs [0-9]+ MiB, over the memory cap of ${below%M} MiB"
  expect_no_file "$in.small.exr"
}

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

# mksat: every storage (exact, fixed point, float32/float64 mean-offset), orders 1-3, texture values.
# INPUT (bake: -r SIZE -d TYPE EXT) | mksat options
sat_cases=$(cat <<'EOF'
1x1 uint8 png|
1x37 half exr|
37x1 uint16 tif|
17x33 uint8 png|--mode exact64
300x200 half exr|
300x200 float exr|--mode exact64
120x90 uint16 tif|--mode exact128
1x1 float exr|
1x37 float exr|
37x1 float exr|--mode float64
300x200 float exr|
61x47 half exr|--mode float32
45x38 uint8 png|--mode float64
37x1 uint8 png|--order 2
17x33 uint16 tif|--order 3
61x47 half exr|--order 2
300x200 float exr|--order 3
45x38 uint8 png|--texture
61x47 half exr|--texture
17x33 uint8 png|--texture --order 2
EOF
)
while IFS='|' read -r input opts; do
  read -r res type ext <<<"$input"
  src=sat.$res.$type.$ext
  bake-marble -q -r "$res" -d "$type" -o "$src" || fail "input $src"
  name=mksat.$res.$type.$(echo "$opts" | tr -cd 'a-z0-9')
  # shellcheck disable=SC2086
  both_ways "$name" mksat -q "$src" $opts
  [ "$(json "$name.on.json" 'd["storage"]')" = "$(json "$name.off.json" 'd["storage"]')" ] && ok || fail "$name: storage differs"
done <<<"$sat_cases"
# 1024² RGB half: 6 MiB of pixels, a 24 MiB table; auto under 16 MiB streams, 1 MiB refuses.
bake-marble -q -r 1024 -d half -o s1k.exr
capped mksat s1k.exr 16M 1M
# 2048² RGB float: a float32 table, 96 MiB in memory, about 17 MiB streamed (three passes).
bake-marble -q -r 2048 -d float -o f2k.exr
capped mksat f2k.exr 40M 4M
bake-noise -q -r 16 -d float -o f16.exr
expect_status 2 mksat f16.exr -o u.exr --streaming on --order 2 --mode float32  # the in-memory usage error
expect_stderr "f16.exr: this table does not stream"
expect_no_file u.exr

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
