// The fused 3×3 normal row (normal_internal.h): vertical pass, then slopes, length and the
// interleaved store in one loop, so a row's intermediates stay in L1 (the generic path in
// normal.cpp makes six passes over row buffers). Compiled three times and chosen at run time;
// PARVO_NO_SIMD forces the baseline, PARVO_NO_AVX512 AVX2 (tests compare their outputs).
#include "normal_internal.h"
#include <parvo/detail/simd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>

namespace parvo::detail {

namespace {

#define PARVO_NORMAL_INLINE inline __attribute__((always_inline))

constexpr std::uint32_t kInf = 0x7f800000u;

// max(|gx|, |gy|) as normal.cpp's std::max chain takes it, in bits (the order of non-negative
// floats): a NaN gx drops the pair, a NaN gy drops only itself.
PARVO_NORMAL_INLINE std::uint32_t pair_max(float gx, float gy) {
    const std::uint32_t bx = std::bit_cast<std::uint32_t>(std::fabs(gx)), by0 = std::bit_cast<std::uint32_t>(std::fabs(gy));
    const std::uint32_t by = by0 > kInf ? 0u : by0;
    return bx > kInf ? 0u : (bx > by ? bx : by);
}

// The smallest float bits t with double(t)·|st| > 1e18 (normal.cpp's test for the scaled path):
// the test is monotone in t, so a row needs it exactly when some pair_max reaches t.
inline std::uint32_t big_threshold(float st) {
    std::uint32_t lo = 0, hi = kInf + 1;  // the answer is in [lo, hi); kInf + 1: never
    while (lo < hi) {
        const std::uint32_t mid = lo + (hi - lo) / 2;
        if (double(std::bit_cast<float>(mid)) * std::fabs(st) > 1e18) hi = mid; else lo = mid + 1;
    }
    return lo;
}

template <int NC>
PARVO_NORMAL_INLINE bool row_body(const NormalRow3& k, const float* __restrict a, const float* __restrict b,
                                  const float* __restrict c, int w, float* __restrict vs, float* __restrict vd,
                                  float* __restrict p) {
    const float s0 = k.s0, s1 = k.s1, s2 = k.s2, d0 = k.d0, d1 = k.d1, d2 = k.d2;
    for (int x = 0; x < w; ++x) {
        vs[x + 1] = s0 * a[x] + s1 * b[x] + s2 * c[x];
        vd[x + 1] = d0 * a[x] + d1 * b[x] + d2 * c[x];
    }
    vs[0] = k.lo < 0 ? 0.f : vs[1 + k.lo], vd[0] = k.lo < 0 ? 0.f : vd[1 + k.lo];
    vs[w + 1] = k.hi < 0 ? 0.f : vs[1 + k.hi], vd[w + 1] = k.hi < 0 ? 0.f : vd[1 + k.hi];
    const float st = k.st, vst = k.vsign * k.st, off = k.off, mul = k.mul;
    const std::uint32_t limit = big_threshold(st);
    std::uint32_t big = 0;  // 1 when some slope needs the scaled path
    for (int x = 0; x < w; ++x) {
        const float gx = d0 * vs[x] + d1 * vs[x + 1] + d2 * vs[x + 2];
        const float gy = s0 * vd[x] + s1 * vd[x + 1] + s2 * vd[x + 2];
        big |= std::uint32_t(pair_max(gx, gy) >= limit);
        const float nx = -st * gx, ny = vst * gy;
        const float inv = mul / std::sqrt(nx * nx + ny * ny + 1.f);
        p[NC * x] = nx * inv + off, p[NC * x + 1] = ny * inv + off;
        if constexpr (NC == 3) p[NC * x + 2] = inv + off;
    }
    return big == 0;
}

#define PARVO_NORMAL_DISPATCH(name, attr)                                                                     \
    attr bool name(const NormalRow3& k, const float* a, const float* b, const float* c, int w, float* vs,   \
                   float* vd, float* p) {                                                                   \
        return k.nc == 3 ? row_body<3>(k, a, b, c, w, vs, vd, p) : row_body<2>(k, a, b, c, w, vs, vd, p); \
    }
#if defined(__x86_64__)
PARVO_NORMAL_DISPATCH(row_avx512, __attribute__((target("avx512f,avx512dq,avx512vl,avx512bw"))))
PARVO_NORMAL_DISPATCH(row_avx2, __attribute__((target("avx2"))))
#endif
// Elsewhere (arm64) only the baseline, which the compiler vectorises for NEON.
PARVO_NORMAL_DISPATCH(row_base, )
#undef PARVO_NORMAL_DISPATCH

#if defined(__x86_64__)
bool avx512_available() {
    static const bool yes = simd::available() && __builtin_cpu_supports("avx512f") &&
                            __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
                            __builtin_cpu_supports("avx512bw") && !std::getenv("PARVO_NO_AVX512");
    return yes;
}
#endif

}  // namespace

bool normal_row3(const NormalRow3& k, const float* a, const float* b, const float* c, int w, float* vs, float* vd,
                 float* p) {
#if defined(__x86_64__)
    if (avx512_available()) return row_avx512(k, a, b, c, w, vs, vd, p);
    if (simd::available()) return row_avx2(k, a, b, c, w, vs, vd, p);
#endif
    return row_base(k, a, b, c, w, vs, vd, p);
}

}  // namespace parvo::detail
