// Half to float and back with F16C: 8 values per instruction instead of a 256 KiB table lookup
// (or Imath's bit twiddling) each.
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

namespace {
// Imath's float for the NaN half h (its table keeps a signalling NaN signalling).
float imath_nan(std::uint16_t h) {
    const std::uint32_t u = (std::uint32_t(h & 0x8000u) << 16) | 0x7f800000u | (std::uint32_t(h & 0x3ffu) << 13);
    float f;
    __builtin_memcpy(&f, &u, 4);
    return f;
}
}  // namespace

// F16C quietens signalling NaNs (0x7c01-0x7dff and their negatives), which Imath's table keeps:
// NaN lanes take Imath's bits, so every build reads the same floats.
void half_to_float(const std::uint16_t* in, float* out, std::size_t n) {
    const __m128i abs = _mm_set1_epi16(0x7fff), inf = _mm_set1_epi16(0x7c00);
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        const __m128i h = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i));
        _mm256_storeu_ps(out + i, _mm256_cvtph_ps(h));
        if (_mm_movemask_epi8(_mm_cmpgt_epi16(_mm_and_si128(h, abs), inf)))
            for (std::size_t k = i; k < i + 8; ++k)
                if ((in[k] & 0x7fff) > 0x7c00) out[k] = imath_nan(in[k]);
    }
    for (; i < n; ++i)
        out[i] = (in[i] & 0x7fff) > 0x7c00 ? imath_nan(in[i]) : _mm_cvtss_f32(_mm_cvtph_ps(_mm_cvtsi32_si128(in[i])));
}

namespace {
// Imath's NaN: sign, all-ones exponent, the top 10 mantissa bits (at least one set).
std::uint16_t nan_half(float f) {
    std::uint32_t u = 0;
    __builtin_memcpy(&u, &f, 4);
    const std::uint32_t m = (u & 0x7fffff) >> 13;
    return std::uint16_t(((u >> 16) & 0x8000) | 0x7c00 | m | (m == 0));
}
}  // namespace

void float_to_half(const float* in, std::uint16_t* out, std::size_t n) {
    constexpr int round = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        const __m256 x = _mm256_loadu_ps(in + i);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), _mm256_cvtps_ph(x, round));
        if (_mm256_movemask_ps(_mm256_cmp_ps(x, x, _CMP_UNORD_Q)))
            for (std::size_t k = i; k < i + 8; ++k)
                if (in[k] != in[k]) out[k] = nan_half(in[k]);
    }
    for (; i < n; ++i)
        out[i] = in[i] != in[i] ? nan_half(in[i])
                                : std::uint16_t(_mm_extract_epi16(_mm_cvtps_ph(_mm_set_ss(in[i]), round), 0));
}

}  // namespace parvo::detail::simd

#if defined(__clang__)
#pragma clang attribute pop
#endif
