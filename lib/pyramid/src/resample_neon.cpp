// NEON horizontal pass of the resampler for 3 and 4 interleaved float channels, the arm64 twin
// of resample_avx2.cpp: a pixel's channels in two float64x2 registers, each tap one multiply and
// one add in double (no FMA: the build sets -ffp-contract=off), min/max written as the
// comparisons std::min/std::max make, so the output has the scalar loop's bits.
#include "resample_internal.h"

#include <arm_neon.h>

#include <limits>

namespace parvo::detail::simd {

namespace {

template <int NC> inline void store(float* o, float32x4_t v) {
    if constexpr (NC == 4) {
        vst1q_f32(o, v);
    } else {  // the fourth lane is the next value in the row, never stored
        vst1_f32(o, vget_low_f32(v));
        vst1q_lane_f32(o + 2, v, 2);
    }
}

// G outputs at a time, as in resample_avx2.cpp: independent chains, each in tap order.
template <int NC, int G>
void outputs(const float* in, const HorizontalTaps& h, int x, float* out, float* lo, float* hi) {
    const int taps = h.taps;
    const float32x4_t big = vdupq_n_f32(std::numeric_limits<float>::max());
    float64x2_t a0[G], a1[G];
    float32x4_t l[G], u[G];
    for (int g = 0; g < G; ++g) a0[g] = a1[g] = vdupq_n_f64(0.0), l[g] = big, u[g] = vnegq_f32(big);
    const std::size_t base = std::size_t(x) * taps;
    for (int t = 0; t < taps; ++t)
        for (int g = 0; g < G; ++g) {
            const std::size_t k = base + std::size_t(g) * taps + t;
            const float32x4_t p = vld1q_f32(in + std::size_t(h.index[k]) * NC);
            const float64x2_t w = vdupq_n_f64(h.weight[k]);
            a0[g] = vaddq_f64(a0[g], vmulq_f64(w, vcvt_f64_f32(vget_low_f32(p))));
            a1[g] = vaddq_f64(a1[g], vmulq_f64(w, vcvt_high_f64_f32(p)));
            if (lo) {  // std::min(l, q) is q < l ? q : l; std::max(u, q) is q > u ? q : u
                const float32x4_t q = vld1q_f32(in + std::size_t(h.range_index[k]) * NC);
                l[g] = vbslq_f32(vcltq_f32(q, l[g]), q, l[g]);
                u[g] = vbslq_f32(vcgtq_f32(q, u[g]), q, u[g]);
            }
        }
    for (int g = 0; g < G; ++g) {
        const std::size_t o = std::size_t(x + g) * NC;
        store<NC>(out + o, vcvt_high_f32_f64(vcvt_f32_f64(a0[g]), a1[g]));
        if (lo) store<NC>(lo + o, l[g]), store<NC>(hi + o, u[g]);
    }
}

}  // namespace

}  // namespace parvo::detail::simd

#include "resample_row.h"
