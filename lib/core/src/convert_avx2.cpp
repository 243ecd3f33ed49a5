// Half to float with F16C: 8 values per instruction instead of a 256 KiB table lookup each.
// The target pragma comes after the includes, as in sat_kernels_avx2.cpp.
#include <parvo/detail/simd.h>

#include <immintrin.h>

// clang ignores the GCC pragma; its attribute pragma does the same for the functions below.
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2,f16c"))), apply_to = function)
#else
#pragma GCC target("avx2,f16c")
#endif

namespace parvo::detail::simd {

void half_to_float(const std::uint16_t* in, float* out, std::size_t n) {
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8)
        _mm256_storeu_ps(out + i, _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i))));
    for (; i < n; ++i) out[i] = _mm_cvtss_f32(_mm_cvtph_ps(_mm_cvtsi32_si128(in[i])));
}

}  // namespace parvo::detail::simd

#if defined(__clang__)
#pragma clang attribute pop
#endif
