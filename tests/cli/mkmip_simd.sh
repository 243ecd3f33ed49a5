# The AVX2 kernels (resampler taps, half conversion) give the same bits as the scalar code:
# pyramids built with and without PARVO_NO_SIMD are byte-identical, for 3 and 4 channels, odd
# sizes, every wrap mode and kernels with and without negative lobes (range clamp on and off).
. "$(dirname "$0")/../lib/common.sh"

oiiotool --pattern noise:type=gaussian:mean=0.5:stddev=0.3 77x41 3 --pattern checker:width=5:height=3 77x41 3 \
  --add -d half -o "$T/rgb.exr"
oiiotool --pattern noise:type=uniform:min=0:max=1 53x67 4 -d uint8 -o "$T/rgba.png"
cases=("lanczos3 black" "lanczos3 periodic --allow-negative" "kaiser clamp" "mitchell mirror" "box periodic")
for input in rgb.exr rgba.png; do
  for c in "${cases[@]}"; do
    read -r filter wrap extra <<<"$c"
    args=("$T/$input" -f "$filter" --wrap "$wrap" --construction direct $extra -d float)
    mkmip "${args[@]}" -o "$T/simd.exr" && PARVO_NO_SIMD=1 mkmip "${args[@]}" -o "$T/scalar.exr" \
      || { fail "$input $c: mkmip failed"; continue; }
    # Same pixels in every level (the headers differ only in the write time).
    if idiff -a -fail 0 -warn 0 "$T/simd.exr" "$T/scalar.exr" >/dev/null; then ok; else fail "$input $c: SIMD and scalar differ"; fi
  done
done
finish
