// The end of resample_neon.cpp, included after its kernel
// outputs<NC, G> (and after its target pragma, so that this code is compiled for the same
// target): groups of four outputs, then one at a time, and the entry point. (resample_avx2.cpp
// has its own, with a by-offset run.)
#pragma once

namespace parvo::detail::simd {

namespace {
template <int NC>
void row(const float* in, const HorizontalTaps& h, int mw, float* out, float* lo, float* hi) {
    int x = 0;
    for (; x + 4 <= mw; x += 4) outputs<NC, 4>(in, h, x, out, lo, hi);
    for (; x < mw; ++x) outputs<NC, 1>(in, h, x, out, lo, hi);
}
}  // namespace

void filter_row_f32(const float* in, int nc, const HorizontalTaps& h, int mw, float* out, float* lo, float* hi) {
    if (nc == 3) row<3>(in, h, mw, out, lo, hi);
    else row<4>(in, h, mw, out, lo, hi);
}

}  // namespace parvo::detail::simd
