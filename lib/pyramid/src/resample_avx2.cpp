// AVX2 horizontal pass of the resampler for 3 and 4 interleaved float channels: one pixel's
// channels sit in the lanes of a __m256d, so a tap is one multiply and one add for all channels
// (the scalar loop does them channel by channel). Same products, same order, no FMA: the output
// has the same bits with or without AVX2. This pass dominates wide kernels (Lanczos-3 built
// directly: 6·2^k taps per output at level k).
//
// The target pragma comes after the includes and available(), as in sat_kernels_avx2.cpp.
#include "resample_internal.h"

#include <immintrin.h>

#include <cstdlib>
#include <limits>

namespace parvo::detail::simd {

bool available() {
    // Every AVX2 CPU has F16C (Haswell, Excavator and later); clang 14 cannot test "f16c".
    static const bool cpu = __builtin_cpu_supports("avx2");
    return cpu && !std::getenv("PARVO_NO_SIMD");  // the variable forces the scalar loop (tests)
}

}  // namespace parvo::detail::simd

// clang ignores the GCC pragma; its attribute pragma does the same for the functions below.
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC target("avx2")
#endif

namespace parvo::detail::simd {

namespace {

// Three channels: the fourth lane is the next value in the row (the caller pads the row), never
// stored.
template <int NC> inline void store(float* o, __m128 v) {
    if constexpr (NC == 4) {
        _mm_storeu_ps(o, v);
    } else {
        _mm_storel_pi(reinterpret_cast<__m64*>(o), v);
        _mm_store_ss(o + 2, _mm_movehl_ps(v, v));
    }
}

// G outputs at a time: their sums are independent chains, so the adds' latency overlaps while
// each output still adds its taps in order.
template <int NC, int G>
void outputs(const float* in, const HorizontalTaps& h, int x, float* out, float* lo, float* hi) {
    const int taps = h.taps;
    const __m128 big = _mm_set1_ps(std::numeric_limits<float>::max());
    __m256d acc[G];
    __m128 l[G], u[G];
    for (int g = 0; g < G; ++g) acc[g] = _mm256_setzero_pd(), l[g] = big, u[g] = _mm_sub_ps(_mm_setzero_ps(), big);
    const std::size_t base = std::size_t(x) * taps;
    for (int t = 0; t < taps; ++t)
        for (int g = 0; g < G; ++g) {
            const std::size_t k = base + std::size_t(g) * taps + t;
            const __m128 p = _mm_loadu_ps(in + std::size_t(h.index[k]) * NC);
            acc[g] = _mm256_add_pd(acc[g], _mm256_mul_pd(_mm256_set1_pd(h.weight[k]), _mm256_cvtps_pd(p)));
            if (lo) {  // operand order as std::min(l, p) / std::max(l, p)
                const __m128 q = _mm_loadu_ps(in + std::size_t(h.range_index[k]) * NC);
                l[g] = _mm_min_ps(q, l[g]);
                u[g] = _mm_max_ps(q, u[g]);
            }
        }
    for (int g = 0; g < G; ++g) {
        const std::size_t o = std::size_t(x + g) * NC;
        store<NC>(out + o, _mm256_cvtpd_ps(acc[g]));
        if (lo) store<NC>(lo + o, l[g]), store<NC>(hi + o, u[g]);
    }
}

}  // namespace

}  // namespace parvo::detail::simd

#include "resample_row.h"

#if defined(__clang__)
#pragma clang attribute pop
#endif
