// AVX2 versions of the hot row kernels (8-bit and float input, 1 or 4 channels). Each computes
// exactly what its scalar twin in sat_kernels.h computes, in the same order of additions, so
// float tables have the same bits with or without AVX2. Used when the CPU has AVX2.
#pragma GCC target("avx2")
#include "sat_kernels.h"

#include <immintrin.h>

namespace parvo::detail::kernels::avx2 {

namespace {

// Inclusive prefix of 8 uint32 lanes.
inline __m256i prefix8(__m256i v) {
    v = _mm256_add_epi32(v, _mm256_slli_si256(v, 4));
    v = _mm256_add_epi32(v, _mm256_slli_si256(v, 8));
    __m256i t = _mm256_shuffle_epi32(v, 0xFF);  // each 128-bit lane's total
    t = _mm256_permute2x128_si256(t, t, 0x08);  // lower lane's total, into the upper lane
    return _mm256_add_epi32(v, t);
}

// The float block prefix of sat_kernels.h: [d0, d0+d1, (d1+d2)+d0, (d2+d3)+(d0+d1)].
inline __m256d prefix4(__m256d v) {
    const __m256d s1 = _mm256_blend_pd(_mm256_permute4x64_pd(v, 0x90), _mm256_setzero_pd(), 0x1);
    v = _mm256_add_pd(v, s1);
    return _mm256_add_pd(v, _mm256_permute2f128_pd(v, v, 0x08));
}

inline __m256d load4(const float* p) { return _mm256_cvtps_pd(_mm_loadu_ps(p)); }

template <class Word> inline void store4(Word* p, __m256d v) {
    if constexpr (sizeof(Word) == 4) _mm_storeu_ps(reinterpret_cast<float*>(p), _mm256_cvtpd_ps(v));
    else _mm256_storeu_pd(reinterpret_cast<double*>(p), v);
}

}  // namespace

void row_u8_u32_c1(const std::uint8_t* in, std::uint32_t* acc, std::uint32_t* out, int w) {
    __m256i carry = _mm256_setzero_si256();
    const __m256i last = _mm256_set1_epi32(7);
    int x = 0;
    for (; x + 16 <= w; x += 16) {
        const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + x));
        __m256i p0 = prefix8(_mm256_cvtepu8_epi32(b));
        __m256i p1 = prefix8(_mm256_cvtepu8_epi32(_mm_srli_si128(b, 8)));
        p1 = _mm256_add_epi32(p1, _mm256_permutevar8x32_epi32(p0, last));
        p0 = _mm256_add_epi32(p0, carry);
        p1 = _mm256_add_epi32(p1, carry);
        carry = _mm256_permutevar8x32_epi32(p1, last);
        const __m256i a0 = _mm256_add_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(acc + x)), p0);
        const __m256i a1 = _mm256_add_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(acc + x + 8)), p1);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(acc + x), a0);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(acc + x + 8), a1);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x), a0);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x + 8), a1);
    }
    std::uint32_t s = std::uint32_t(_mm256_extract_epi32(carry, 0));
    for (; x < w; ++x) {
        s += in[x];
        out[x] = acc[x] += s;
    }
}

void row_u8_u32_c4(const std::uint8_t* in, std::uint32_t* acc, std::uint32_t* out, int w) {
    __m128i s = _mm_setzero_si128();
    for (int x = 0; x < w; ++x) {
        s = _mm_add_epi32(s, _mm_cvtepu8_epi32(_mm_cvtsi32_si128(*reinterpret_cast<const int*>(in + 4 * x))));
        const __m128i a = _mm_add_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(acc + 4 * x)), s);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(acc + 4 * x), a);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 4 * x), a);
    }
}

// Float, one channel: blocks of 8 as in sat_kernels.h's float_row_c1.
template <class Word>
void row_f32_c1(const float* in, double* acc, Word* out, int w, double off, double* mx, double* abs4) {
    const __m256d o = _mm256_set1_pd(off), sign = _mm256_set1_pd(-0.0);
    __m256d carry = _mm256_setzero_pd(), m = _mm256_setzero_pd(), a = _mm256_loadu_pd(abs4);
    int x = 0;
    for (; x + 8 <= w; x += 8) {
        const __m256d d0 = _mm256_sub_pd(load4(in + x), o), d1 = _mm256_sub_pd(load4(in + x + 4), o);
        a = _mm256_add_pd(a, _mm256_andnot_pd(sign, d0));
        a = _mm256_add_pd(a, _mm256_andnot_pd(sign, d1));
        __m256d f0 = prefix4(d0), f1 = prefix4(d1);
        f1 = _mm256_add_pd(f1, _mm256_permute4x64_pd(f0, 0xFF));
        f0 = _mm256_add_pd(f0, carry);
        f1 = _mm256_add_pd(f1, carry);
        carry = _mm256_permute4x64_pd(f1, 0xFF);
        const __m256d a0 = _mm256_add_pd(_mm256_loadu_pd(acc + x), f0);
        const __m256d a1 = _mm256_add_pd(_mm256_loadu_pd(acc + x + 4), f1);
        _mm256_storeu_pd(acc + x, a0);
        _mm256_storeu_pd(acc + x + 4, a1);
        m = _mm256_max_pd(_mm256_andnot_pd(sign, a0), m);  // max_pd(new, m): NaN never replaces m
        m = _mm256_max_pd(_mm256_andnot_pd(sign, a1), m);
        store4(out + x, a0);
        store4(out + x + 4, a1);
    }
    _mm256_storeu_pd(abs4, a);
    double mm[4];
    _mm256_storeu_pd(mm, m);
    for (double v : mm) *mx = v > *mx ? v : *mx;
    if (x < w) float_row_c1_tail(in + x, acc + x, out + x, w - x, off, _mm256_cvtsd_f64(carry), mx, abs4);
}

// Float, four channels: pairs of pixels as in sat_kernels.h's float_row_c4.
template <class Word>
void row_f32_c4(const float* in, double* acc, Word* out, int w, const double* off, double* mx, double* abs) {
    const __m256d o = _mm256_loadu_pd(off), sign = _mm256_set1_pd(-0.0);
    __m256d s = _mm256_setzero_pd(), m = _mm256_loadu_pd(mx), a = _mm256_loadu_pd(abs);
    int x = 0;
    for (; x + 2 <= w; x += 2) {
        const __m256d p0 = _mm256_sub_pd(load4(in + 4 * x), o), p1 = _mm256_sub_pd(load4(in + 4 * x + 4), o);
        a = _mm256_add_pd(a, _mm256_andnot_pd(sign, p0));
        a = _mm256_add_pd(a, _mm256_andnot_pd(sign, p1));
        const __m256d s0 = _mm256_add_pd(s, p0);
        s = _mm256_add_pd(s, _mm256_add_pd(p0, p1));
        const __m256d a0 = _mm256_add_pd(_mm256_loadu_pd(acc + 4 * x), s0);
        const __m256d a1 = _mm256_add_pd(_mm256_loadu_pd(acc + 4 * x + 4), s);
        _mm256_storeu_pd(acc + 4 * x, a0);
        _mm256_storeu_pd(acc + 4 * x + 4, a1);
        m = _mm256_max_pd(_mm256_andnot_pd(sign, a0), m);
        m = _mm256_max_pd(_mm256_andnot_pd(sign, a1), m);
        store4(out + 4 * x, a0);
        store4(out + 4 * x + 4, a1);
    }
    _mm256_storeu_pd(mx, m);
    _mm256_storeu_pd(abs, a);
    if (x < w) {
        double sv[4];
        _mm256_storeu_pd(sv, s);
        float_row_c4_tail(in + 4 * x, acc + 4 * x, out + 4 * x, off, sv, mx, abs);
    }
}

template void row_f32_c1<float>(const float*, double*, float*, int, double, double*, double*);
template void row_f32_c1<double>(const float*, double*, double*, int, double, double*, double*);
template void row_f32_c4<float>(const float*, double*, float*, int, const double*, double*, double*);
template void row_f32_c4<double>(const float*, double*, double*, int, const double*, double*, double*);

}  // namespace parvo::detail::kernels::avx2
