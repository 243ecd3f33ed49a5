#!/usr/bin/env bash
# Bad options on every tool: unknown enum values, NaN and inf, out-of-range numbers, bad memory
# sizes, unknown options, conflicting flags. Each is a usage error: exit status 2, a message
# naming the option (enums list the valid choices), nothing written. The input is a good image,
# so any other outcome is the option's fault. Rows go to ../reliability/bad_options.tsv.
set -uo pipefail
. "$(dirname "$0")/../lib/reliability.sh"
"$H" --generate 16x16x3 --type uint8 -o in.png

# TOOL | options | what the message must contain
cases=$(cat <<'EOF'
mkmip|--filter nope|box, triangle, lanczos3
mkmip|--round sideways|not one of
mkmip|--coverage nan|not finite
mkmip|--coverage inf|not finite
mkmip|--coverage 2|outside
mkmip|--tile 3|--tile '3' must be W or WxH with sides 8..4096
mkmip|--tile 64x2|--tile '64x2' must be W or WxH
mkmip|--max-memory 12Q|unknown unit
mkmip|--max-memory -1G|memory size
mkmip|--cache-max 1G|--cache
mksat|--cache c --cache-max 12Q|unknown unit
bake-noise|--cache c --cache-max -1G|memory size
mkmip|--wrap spiral|black, clamp, periodic, mirror
mkmip|--compare other.exr|--compare needs --report
mkmip|--bogus|bogus
mkmip|in.png|both map to the output
mkmip|--udim-seams|needs a UDIM set
mkmip|-|standard input
mksat|--mode quad|auto, exact32, exact64
mksat|--fixnan maybe|none, black, box3
mksat|--samples nan|samples
mksat|--samples 0|samples
mksat|--max-memory 0|at least 1 byte
mksat|--bogus|bogus
mksat|in.png|both map to the output
mknormal|--kernel fancy|central, sobel, prewitt
mknormal|--sigma nan|not finite
mknormal|--sigma inf|not finite
mknormal|--sigma -1|outside
mknormal|--convention up|gl, dx
mknormal|--type int8|uint8,uint16,half,float
mknormal|--max-memory lots|memory size
mknormal|--check-analytic|needs --report
mknormal|--bogus|bogus
mknormal|in.png|both map to the output
mknormal|--compression none --compression-level 3|none has no compression level
mknormal|--compression zip:3 --compression-level 3|already in --compression
mknormal|--compression-level 0|not in range
mkmip|--compression-level 3 --compression lzw|lzw has no compression level
mkmip|--bumpslopes --normal-map|not a normal map
mkmip|--detect shiny|--detect 'shiny' is not one of: constant, opaque, monochrome
mkmip|--channels 2 --detect opaque|--channels sets the channel count
mkmip|--channels 0|not in range
mkmip|--attrib nothing|--attrib 'nothing' is not NAME=VALUE
mkmip|--latlong --wrap periodic|--latlong wraps periodic
mkmip|--latlong --layout rip|lat-long environment map is a MIP pyramid
parvo-maketx|--envlatl --shadow|--shadow is not supported
parvo-maketx|--filter sinc|--filter sinc is not supported
parvo-maketx|--colorconvert srgbb ACEScg|OpenColorIO
parvo-maketx|--bogus|bogus
texrender|--method magic|trilinear
texrender|--lod-bias nan|not finite
texrender|--lod-bias 1e9|outside
texrender|--size 0x5|--size
texrender|--eye 0,inf,0|--eye
texrender|--max-memory 1e9|memory size
texrender|--scene torus|plane
texrender|--bogus|bogus
bake-noise|--noise perlin|trilinear, triquadratic
bake-noise|--frequency nan|not finite
bake-noise|--gain inf|not finite
bake-noise|-r 0x5|resolution
bake-noise|--max-memory 5X|unknown unit
bake-noise|--region 0,0,1,1 --origin 0,0,0|--region replaces
bake-noise|--bogus|bogus
bake-marble|--ramp-interp cubic|linear, catmull-rom, bspline
bake-marble|--ramp 0:zzzzzz,1:ffffff|ramp
bake-marble|--octaves -3|octaves
bake-marble|--max-memory 1.5.5G|memory size
bake-marble|--bogus|bogus
EOF
)

status=0
n=0
while IFS='|' read -r tool opts want; do
  read -r -a args <<<"$opts"
  out=out_$n.exr
  [ "${tool#bake}" != "$tool" ] && out=out_$n.png
  input=(in.png)
  [ "${tool#bake}" != "$tool" ] && input=()
  rc=0
  timeout -s KILL $((10 * ${PARVO_TIME_SCALE:-1})) "$PARVO_BIN/$tool" "${input[@]}" "${args[@]}" -o "$out" >/dev/null 2>err.txt || rc=$?
  line=$(head -1 err.txt)
  verdict=ok
  if [ $rc -ne 2 ]; then verdict="exit status $rc"
  elif ! grep -qF -- "$want" err.txt; then verdict="message lacks '$want'"
  elif [ -e "$out" ]; then verdict="output written"
  fi
  printf '%s\t%s\t%s\t%s\n' "$tool" "$opts" "$verdict" "${line#"$tool: usage error: "}" >>"$table"
  if [ "$verdict" != ok ]; then
    echo "FAIL $tool $opts: $verdict: $(head -2 err.txt)"
    status=1
  fi
  n=$((n + 1))
done <<<"$cases"
echo "bad_options: $n usage errors checked, $(awk -F'\t' '$3 != "ok"' "$table" | wc -l) failed"
exit $status
