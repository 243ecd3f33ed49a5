// AVX2 versions of the hot row kernels (8-bit and float input, 1 or 4 channels). Each computes
// exactly what its scalar twin in sat_kernels.h computes, in the same order of additions, so
// float tables have the same bits with or without AVX2. Used when the CPU has AVX2.
//
// The target pragma comes after every include: inline functions and templates of the headers
// (the scalar twins, std::vector) must not be compiled for AVX2 here, or the linker may keep
// this copy of such a shared symbol for every caller, which then faults on CPUs without AVX2.
#include "sat_kernels.h"

#include <immintrin.h>

#include <algorithm>
#include <vector>

// clang ignores the GCC pragma; its attribute pragma does the same for the functions below.
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC target("avx2")
#endif

namespace parvo::detail::kernels::avx2 {

namespace {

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
// Streaming: four-channel entries are 16 (float) or 32 (double) bytes, always aligned.
template <class Word> inline void stream4(Word* p, __m256d v) {
    if constexpr (sizeof(Word) == 4) _mm_stream_ps(reinterpret_cast<float*>(p), _mm256_cvtpd_ps(v));
    else _mm256_stream_pd(reinterpret_cast<double*>(p), v);
}

}  // namespace

// Column totals of `rows` rows of 8-bit data (stride in bytes): read row by row (sequential,
// what the prefetcher wants), summed in 16-bit lanes of a cached row (257 * 255 < 2^16), and
// widened into tot once per 256 rows.
void totals_u8_u32(const std::uint8_t* in, std::size_t stride, int rows, std::uint32_t* tot, std::size_t n) {
    thread_local std::vector<std::uint16_t> part;
    part.assign(n + 16, 0);
    for (int y0 = 0; y0 < rows; y0 += 256) {
        const int y1 = std::min(rows, y0 + 256);
        for (int y = y0; y < y1; ++y) {
            const std::uint8_t* r = in + std::size_t(y) * stride;
            std::size_t x = 0;
            for (; x + 32 <= n; x += 32) {
                const __m256i b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r + x));
                __m256i* p = reinterpret_cast<__m256i*>(part.data() + x);
                _mm256_storeu_si256(p, _mm256_add_epi16(_mm256_loadu_si256(p), _mm256_cvtepu8_epi16(_mm256_castsi256_si128(b))));
                _mm256_storeu_si256(p + 1, _mm256_add_epi16(_mm256_loadu_si256(p + 1), _mm256_cvtepu8_epi16(_mm256_extracti128_si256(b, 1))));
            }
            for (; x < n; ++x) part[x] = std::uint16_t(part[x] + r[x]);
        }
        for (std::size_t x = 0; x < n; ++x) tot[x] += part[x];
        std::fill(part.begin(), part.end(), std::uint16_t(0));
    }
}

// Column totals of float rows minus the offset, in double, as float_totals in sat_kernels.h:
// rows in groups of four, ((d0 + d1) + (d2 + d3)) added to the cached totals row. c must divide 4.
void totals_f32(const float* in, std::size_t stride, int rows, double* tot, std::size_t n, const double* off, int c) {
    const __m256d o = c == 1 ? _mm256_set1_pd(off[0])
                             : c == 2 ? _mm256_setr_pd(off[0], off[1], off[0], off[1]) : _mm256_loadu_pd(off);
    for (int y = 0; y < rows; y += 4) {
        const int g = std::min(4, rows - y);
        const float* r = in + std::size_t(y) * stride;
        std::size_t x = 0;
        for (; x + 4 <= n; x += 4) {
            __m256d t = _mm256_sub_pd(load4(r + x), o);
            if (g >= 2) t = _mm256_add_pd(t, _mm256_sub_pd(load4(r + stride + x), o));
            if (g == 3) t = _mm256_add_pd(t, _mm256_sub_pd(load4(r + 2 * stride + x), o));
            if (g == 4)
                t = _mm256_add_pd(t, _mm256_add_pd(_mm256_sub_pd(load4(r + 2 * stride + x), o),
                                                   _mm256_sub_pd(load4(r + 3 * stride + x), o)));
            _mm256_storeu_pd(tot + x, _mm256_add_pd(_mm256_loadu_pd(tot + x), t));
        }
        if (x < n) float_totals_group(r + x, stride, g, tot + x, n - x, off, c, x);
    }
}

// A non-null `out` means streaming (PARVO_SAT_STREAM=1): the row goes out with streaming
// stores while prev/acc, a cached buffer, carries the column sums. Otherwise acc is the table
// row itself and prev the row above it, as in cv::integral.
template <bool NT>
void row_u8_u32_c1_impl(const std::uint8_t* in, const std::uint32_t* prev, std::uint32_t* acc, std::uint32_t* out, int w,
                        std::uint32_t s) {
    int x = 0;
    // Scalar up to a 32-byte boundary of the written row: no store straddles two cache lines.
    const std::uint32_t* aligned_to = NT ? out : acc;
    for (; x < w && (reinterpret_cast<std::uintptr_t>(aligned_to + x) & 31) != 0; ++x) {
        s += in[x];
        acc[x] = prev[x] + s;
        if (NT) out[x] = acc[x];
    }
    __m256i carry = _mm256_set1_epi32(int(s));
    const __m256i last = _mm256_set1_epi32(7);
    // Element 7 of each 128-bit lane of 16-bit values, broadcast within the lane.
    const __m256i seventh = _mm256_set1_epi16(0x0F0E);
    for (; x + 16 <= w; x += 16) {
        // The prefix of 16 bytes fits 16 bits (16 * 255): sum in 16-bit lanes, widen once.
        __m256i v = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in + x)));
        v = _mm256_add_epi16(v, _mm256_slli_si256(v, 2));
        v = _mm256_add_epi16(v, _mm256_slli_si256(v, 4));
        v = _mm256_add_epi16(v, _mm256_slli_si256(v, 8));
        const __m256i t = _mm256_shuffle_epi8(v, seventh);
        v = _mm256_add_epi16(v, _mm256_permute2x128_si256(t, t, 0x08));
        __m256i p0 = _mm256_cvtepu16_epi32(_mm256_castsi256_si128(v));
        __m256i p1 = _mm256_cvtepu16_epi32(_mm256_extracti128_si256(v, 1));
        p0 = _mm256_add_epi32(p0, carry);
        p1 = _mm256_add_epi32(p1, carry);
        carry = _mm256_permutevar8x32_epi32(p1, last);
        const __m256i a0 = _mm256_add_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(prev + x)), p0);
        const __m256i a1 = _mm256_add_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(prev + x + 8)), p1);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(acc + x), a0);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(acc + x + 8), a1);
        if constexpr (NT) {
            _mm256_stream_si256(reinterpret_cast<__m256i*>(out + x), a0);
            _mm256_stream_si256(reinterpret_cast<__m256i*>(out + x + 8), a1);
        }
    }
    s = std::uint32_t(_mm256_extract_epi32(carry, 0));
    for (; x < w; ++x) {
        s += in[x];
        acc[x] = prev[x] + s;
        if (NT) out[x] = acc[x];
    }
    if (NT) _mm_sfence();
}
void row_u8_u32_c1(const std::uint8_t* in, const std::uint32_t* prev, std::uint32_t* acc, std::uint32_t* out, int w,
                   std::uint32_t carry) {
    out ? row_u8_u32_c1_impl<true>(in, prev, acc, out, w, carry) : row_u8_u32_c1_impl<false>(in, prev, acc, out, w, carry);
}

template <bool NT>
void row_u8_u32_c4_impl(const std::uint8_t* in, const std::uint32_t* prev, std::uint32_t* acc, std::uint32_t* out, int w,
                        const std::uint32_t* carry) {
    __m128i s = _mm_loadu_si128(reinterpret_cast<const __m128i*>(carry));
    for (int x = 0; x < w; ++x) {
        s = _mm_add_epi32(s, _mm_cvtepu8_epi32(_mm_cvtsi32_si128(*reinterpret_cast<const int*>(in + 4 * x))));
        const __m128i a = _mm_add_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(prev + 4 * x)), s);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(acc + 4 * x), a);
        if constexpr (NT) _mm_stream_si128(reinterpret_cast<__m128i*>(out + 4 * x), a);  // 16-byte entries: aligned
    }
    if (NT) _mm_sfence();
}
void row_u8_u32_c4(const std::uint8_t* in, const std::uint32_t* prev, std::uint32_t* acc, std::uint32_t* out, int w,
                   const std::uint32_t* carry) {
    out ? row_u8_u32_c4_impl<true>(in, prev, acc, out, w, carry) : row_u8_u32_c4_impl<false>(in, prev, acc, out, w, carry);
}

// Float, one channel: blocks of 8 as in sat_kernels.h's float_row_c1_tail.
template <class Word>
void row_f32_c1(const float* in, const double* prev, double* acc, Word* out, int w, double off, double* mx, double* abs4) {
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
        const __m256d a0 = _mm256_add_pd(_mm256_loadu_pd(prev + x), f0);
        const __m256d a1 = _mm256_add_pd(_mm256_loadu_pd(prev + x + 4), f1);
        _mm256_storeu_pd(acc + x, a0);
        _mm256_storeu_pd(acc + x + 4, a1);
        m = _mm256_max_pd(_mm256_andnot_pd(sign, a0), m);  // max_pd(new, m): NaN never replaces m
        m = _mm256_max_pd(_mm256_andnot_pd(sign, a1), m);
        if (out) {
            store4(out + x, a0);
            store4(out + x + 4, a1);
        }
    }
    _mm256_storeu_pd(abs4, a);
    double mm[4];
    _mm256_storeu_pd(mm, m);
    for (double v : mm) *mx = v > *mx ? v : *mx;
    if (x < w)
        float_row_c1_tail(in + x, prev + x, acc + x, out ? out + x : nullptr, w - x, off, _mm256_cvtsd_f64(carry), mx, abs4);
}

// Float, four channels: pairs of pixels as in sat_kernels.h's float_row_c4, two pairs a step
// (one accumulator per lane group of |v - offset|).
template <int Mode, class Word>  // Mode 0: no out, 1: out, 2: out streamed
void row_f32_c4_impl(const float* in, const double* prev, double* acc, Word* out, int w, const double* off, double* mx,
                     double* abs) {
    const __m256d o = _mm256_loadu_pd(off), sign = _mm256_set1_pd(-0.0);
    __m256d s = _mm256_setzero_pd(), m = _mm256_loadu_pd(mx), a[4];
    for (int k = 0; k < 4; ++k) a[k] = _mm256_loadu_pd(abs + 4 * k);
    int x = 0;
    auto pair = [&](std::size_t i, __m256d& a0, __m256d& a1) {
        const __m256d p0 = _mm256_sub_pd(load4(in + i), o), p1 = _mm256_sub_pd(load4(in + i + 4), o);
        a0 = _mm256_add_pd(a0, _mm256_andnot_pd(sign, p0));
        a1 = _mm256_add_pd(a1, _mm256_andnot_pd(sign, p1));
        const __m256d s0 = _mm256_add_pd(s, p0);
        s = _mm256_add_pd(s, _mm256_add_pd(p0, p1));
        const __m256d e0 = _mm256_add_pd(_mm256_loadu_pd(prev + i), s0);
        const __m256d e1 = _mm256_add_pd(_mm256_loadu_pd(prev + i + 4), s);
        _mm256_storeu_pd(acc + i, e0);
        _mm256_storeu_pd(acc + i + 4, e1);
        m = _mm256_max_pd(_mm256_andnot_pd(sign, e0), m);  // max_pd(new, m): NaN never replaces m
        m = _mm256_max_pd(_mm256_andnot_pd(sign, e1), m);
        if constexpr (Mode == 1) store4(out + i, e0), store4(out + i + 4, e1);
        if constexpr (Mode == 2) stream4(out + i, e0), stream4(out + i + 4, e1);
    };
    for (; x + 4 <= w; x += 4) {
        pair(std::size_t(x) * 4, a[0], a[1]);
        pair(std::size_t(x) * 4 + 8, a[2], a[3]);
    }
    if (Mode == 2) _mm_sfence();
    _mm256_storeu_pd(mx, m);
    for (int k = 0; k < 4; ++k) _mm256_storeu_pd(abs + 4 * k, a[k]);
    if (x < w) {
        double sv[4];
        _mm256_storeu_pd(sv, s);
        float_row_c4_from(in, prev, acc, out, x, w, off, sv, mx, abs);
    }
}
template <class Word>
void row_f32_c4(const float* in, const double* prev, double* acc, Word* out, int w, const double* off, double* mx,
                double* abs, bool stream) {
    if (!out) row_f32_c4_impl<0>(in, prev, acc, out, w, off, mx, abs);
    else if (!stream) row_f32_c4_impl<1>(in, prev, acc, out, w, off, mx, abs);
    else row_f32_c4_impl<2>(in, prev, acc, out, w, off, mx, abs);
}

template void row_f32_c1<float>(const float*, const double*, double*, float*, int, double, double*, double*);
template void row_f32_c1<double>(const float*, const double*, double*, double*, int, double, double*, double*);
template void row_f32_c4<float>(const float*, const double*, double*, float*, int, const double*, double*, double*, bool);
template void row_f32_c4<double>(const float*, const double*, double*, double*, int, const double*, double*, double*, bool);

}  // namespace parvo::detail::kernels::avx2

#if defined(__clang__)
#pragma clang attribute pop
#endif
