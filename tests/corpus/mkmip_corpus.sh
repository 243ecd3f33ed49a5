# mkmip over the OpenEXR test images: every image gets a pyramid OIIO reads back with the right
# level sizes, no NaN introduced, and the extreme images behave as specified.
. "$(dirname "$0")/../lib/common.sh"
require_corpus

# expected_sizes W H ROUND: the OpenEXR level chain.
expected_sizes() {
  local w=$1 h=$2 r=$3 k=0 out="" lw lh d
  while :; do
    d=$((1 << k))
    if [ "$r" = up ]; then lw=$(((w + d - 1) / d)); lh=$(((h + d - 1) / d)); else lw=$((w / d)); lh=$((h / d)); fi
    [ $lw -lt 1 ] && lw=1
    [ $lh -lt 1 ] && lh=1
    out="$out${out:+ }${lw}x${lh}"
    [ $lw = 1 ] && [ $lh = 1 ] && break
    k=$((k + 1))
  done
  echo "$out"
}

# data-window size of level 0 as OIIO reports it
size_of() { oiiotool --info "$1" | sed -E 's/^[^:]*: *([0-9]+) x +([0-9]+).*/\1 \2/'; }

# One mkmip and one oiiotool per image (each process start costs ~0.3 s of library loading):
# rounding alternates between down and up, the filter between lanczos3 and box.
i=0
for dir in MultiResolution TestImages DisplayWindow ScanLines Tiles; do
  for f in "$C/$dir"/*.exr "$C/$dir"/*.jpg; do
    [ -e "$f" ] || continue
    name=$(basename "$f")
    case "$name" in AllHalfValues.exr|BrightRingsNanInf.exr) continue ;; esac  # below: non-finite
    i=$((i + 1))
    round=down filter=lanczos3
    [ $((i % 2)) = 0 ] && round=up filter=box
    out="$T/${name%.*}.exr"
    [ "${name##*.}" = jpg ] && out="$T/${name%.*}.tx"
    expect_status 0 mkmip "$f" -o "$out" --round "$round" -f "$filter"
    read -r w h <<<"$(size_of "$f")"
    stats=$(oiiotool -a --stats "$out" 2>/dev/null)
    got=$(echo "$stats" | sed -nE 's/^ *MIP [0-9]+ of [0-9]+ \(([0-9]+) x ([0-9]+)\):.*/\1x\2/p' | tr '\n' ' ' | sed 's/ $//')
    want=$(expected_sizes "$w" "$h" "$round")
    if [ "$got" = "$want" ]; then ok; else fail "$name $round: levels '$got', want '$want'"; fi
    nf=$(echo "$stats" | awk '/NanCount|InfCount/ {for (i = 3; i <= NF; i++) s += $i} END {print s + 0}')
    if [ "$nf" = 0 ]; then ok; else fail "$name: $nf non-finite values in the pyramid"; fi
  done
done
[ "$i" -ge 20 ] && ok || fail "only $i images under $C/{MultiResolution,TestImages,DisplayWindow,ScanLines,Tiles}"

# Non-finite input: refused by default (count and first position), repaired on request.
for name in AllHalfValues BrightRingsNanInf; do
  expect_status 1 mkmip "$C/TestImages/$name.exr" -o "$T/$name.exr"
  expect_stderr "^mkmip: error: .*$name.exr: [0-9]+ non-finite values \(first at x=[0-9]+, y=[0-9]+"
  expect_no_file "$T/$name.exr"
  for fix in black box3; do
    expect_status 0 mkmip "$C/TestImages/$name.exr" -o "$T/$name-$fix.exr" --fixnan $fix
    nf=$(nonfinite_count "$T/$name-$fix.exr")
    if [ "$nf" = 0 ]; then ok; else fail "$name --fixnan $fix: $nf non-finite values remain"; fi
  done
done

# ±1e38 floats: finite output with every filter (no overflow to inf on the way).
for f in box lanczos3 kaiser; do
  expect_status 0 mkmip "$C/TestImages/WideFloatRange.exr" -o "$T/wide-$f.exr" -f $f
  nf=$(nonfinite_count "$T/wide-$f.exr")
  if [ "$nf" = 0 ]; then ok; else fail "WideFloatRange -f $f: $nf non-finite values"; fi
done

# HDR rings over 1000 with negative-lobe filters: no negative output unless asked.
for f in lanczos3 kaiser mitchell; do
  expect_status 0 mkmip "$C/TestImages/BrightRings.exr" -o "$T/rings-$f.exr" -f $f
  m=$(min_value "$T/rings-$f.exr")
  if awk "BEGIN {exit !($m >= 0)}"; then ok; else fail "BrightRings -f $f: minimum $m < 0"; fi
done
expect_status 0 mkmip "$C/TestImages/BrightRings.exr" -o "$T/rings-neg.exr" -f lanczos3 --allow-negative
m=$(min_value "$T/rings-neg.exr")
if awk "BEGIN {exit !($m < 0)}"; then ok; else fail "--allow-negative kept no overshoot (min $m)"; fi

# The level colours of ColorCodedLevels are a pyramid OpenEXR wrote; ours rebuilt from level 0
# keeps level 0 bit for bit.
expect_status 0 mkmip "$C/MultiResolution/ColorCodedLevels.exr" -o "$T/ccl.exr"
if idiff "$C/MultiResolution/ColorCodedLevels.exr" "$T/ccl.exr" >/dev/null 2>&1; then ok; else fail "ColorCodedLevels level 0 changed"; fi
finish
