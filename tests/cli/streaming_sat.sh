#!/usr/bin/env bash
# mksat --streaming auto|on|off: every table the streamed path writes (exact, fixed point,
# float32/float64 mean-offset, orders 1-3, texture values) is the in-memory path's bytes; a small
# --max-memory makes auto stream, one below the streaming set refuses; what does not stream is a
# usage error.
. "$(dirname "$0")/../lib/common.sh"
. "$(dirname "$0")/../lib/streaming.sh"
cd "$T"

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

finish
