// AVX-512 versions of the 8-bit one-channel row kernel (exact integers: any order of additions
// gives the same table) and of the float four-channel kernels, which add in the order of their
// scalar twins in sat_kernels.h, so float tables keep the same bits.
#include "sat_kernels.h"

#include <immintrin.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>

namespace parvo::detail::kernels::avx512 {

// Compiled for any x86-64: it runs before anyone knows the CPU has AVX-512.
bool available() {
    static const bool cpu = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw");
    return cpu && !std::getenv("PARVO_NO_SIMD") && !std::getenv("PARVO_NO_AVX512");
}

}  // namespace parvo::detail::kernels::avx512

// After the includes and available() (see sat_kernels_avx2.cpp).
// clang ignores the GCC pragma; its attribute pragma does the same for the functions below.
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx512f,avx512bw"))), apply_to = function)
#else
#pragma GCC target("avx512f,avx512bw")
// GCC 12 flags the intrinsics' own _mm512_undefined_epi32() pass-through operands.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace parvo::detail::kernels::avx512 {

namespace {

template <bool NT>
void row_impl(const std::uint8_t* in, const std::uint32_t* prev, std::uint32_t* acc, std::uint32_t* out, int w,
              std::uint32_t s) {
    int x = 0;
    const std::uint32_t* aligned_to = NT ? out : acc;  // no store straddles two cache lines
    for (; x < w && (reinterpret_cast<std::uintptr_t>(aligned_to + x) & 63) != 0; ++x) {
        s += in[x];
        acc[x] = prev[x] + s;
        if (NT) out[x] = acc[x];
    }
    const __m512i zero = _mm512_setzero_si512(), last = _mm512_set1_epi32(15);
    __m512i carry = _mm512_set1_epi32(int(s));
    for (; x + 32 <= w; x += 32) {
        __m512i v = _mm512_cvtepu8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(in + x)));
        // Shift by one 16-bit lane across the register: within dwords, plus the previous
        // dword's high half; then by 1, 2, 4, 8 dwords (valignd against zero).
        const __m512i up1 = _mm512_or_si512(_mm512_slli_epi32(v, 16), _mm512_srli_epi32(_mm512_alignr_epi32(v, zero, 15), 16));
        v = _mm512_add_epi16(v, up1);
        v = _mm512_add_epi16(v, _mm512_alignr_epi32(v, zero, 15));
        v = _mm512_add_epi16(v, _mm512_alignr_epi32(v, zero, 14));
        v = _mm512_add_epi16(v, _mm512_alignr_epi32(v, zero, 12));
        v = _mm512_add_epi16(v, _mm512_alignr_epi32(v, zero, 8));
        __m512i p0 = _mm512_cvtepu16_epi32(_mm512_castsi512_si256(v));
        __m512i p1 = _mm512_cvtepu16_epi32(_mm512_extracti64x4_epi64(v, 1));
        p0 = _mm512_add_epi32(p0, carry);
        p1 = _mm512_add_epi32(p1, carry);
        carry = _mm512_permutexvar_epi32(last, p1);
        const __m512i a0 = _mm512_add_epi32(_mm512_loadu_si512(prev + x), p0);
        const __m512i a1 = _mm512_add_epi32(_mm512_loadu_si512(prev + x + 16), p1);
        _mm512_storeu_si512(acc + x, a0);
        _mm512_storeu_si512(acc + x + 16, a1);
        if constexpr (NT) {
            _mm512_stream_si512(reinterpret_cast<__m512i*>(out + x), a0);
            _mm512_stream_si512(reinterpret_cast<__m512i*>(out + x + 16), a1);
        }
    }
    s = std::uint32_t(_mm_cvtsi128_si32(_mm512_castsi512_si128(carry)));
    for (; x < w; ++x) {
        s += in[x];
        acc[x] = prev[x] + s;
        if (NT) out[x] = acc[x];
    }
    if (NT) _mm_sfence();
}

// Table rows start on 16- or 32-byte boundaries. Entries go out in aligned 64-byte chunks, each
// the end of one vector and the start of the next (valignd), so streaming stores fill whole
// lines and no store splits one. SH: 32-bit words before the row's first 64-byte boundary.
template <int SH, bool NT>
class Chunks {
public:
    explicit Chunks(void* out) : p_(static_cast<char*>(out)) {}
    void push(__m512i v) {
        if (n_++ == 0) pieces(v, 0, SH * 4, p_);
        else put(p_ + SH * 4 + 64 * (n_ - 2), _mm512_alignr_epi32(v, prev_, SH));
        prev_ = v;
    }
    void finish() {
        if (n_) pieces(prev_, SH * 4, 64, p_ + 64 * (n_ - 1));
        if (NT) _mm_sfence();
    }

private:
    static void put(char* dst, __m512i v) {
        if constexpr (NT) _mm512_stream_si512(reinterpret_cast<__m512i*>(dst), v);
        else _mm512_store_si512(dst, v);
    }
    static void pieces(__m512i v, int from, int to, char* base) {  // 16-byte parts [from, to) of v
        alignas(64) char tmp[64];
        _mm512_store_si512(tmp, v);
        for (int b = from; b < to; b += 16) {
            const __m128i q = _mm_load_si128(reinterpret_cast<const __m128i*>(tmp + b));
            if constexpr (NT) _mm_stream_si128(reinterpret_cast<__m128i*>(base + b), q);
            else _mm_storeu_si128(reinterpret_cast<__m128i*>(base + b), q);
        }
    }
    char* p_;
    __m512i prev_ = _mm512_setzero_si512();
    int n_ = 0;
};

inline __m512d load8(const float* p) { return _mm512_cvtps_pd(_mm256_loadu_ps(p)); }

// Two pixels per register. Per pair, t = [p0 | p0 + p1] and its total in both halves: the
// running sum s gains one addition per pair, as in float_row_c4.
template <int Mode, int SH, class Word>  // Mode 0: no out, 1: out, 2: out streamed
void row_f32_c4_impl(const float* in, const double* prev, double* acc, Word* out, int w, const double* off, double* mx,
                     double* abs) {
    const __m512d o = _mm512_broadcast_f64x4(_mm256_loadu_pd(off));
    __m512d s = _mm512_setzero_pd(), m0 = _mm512_broadcast_f64x4(_mm256_loadu_pd(mx)), m1 = m0;
    __m512d a0 = _mm512_loadu_pd(abs), a1 = _mm512_loadu_pd(abs + 8);  // lanes (x % 4) * 4 + c
    Chunks<SH, Mode == 2> chunks(out);
    int x = 0;
    for (; x + 4 <= w; x += 4) {
        const std::size_t i = std::size_t(x) * 4;
        const __m512d p0 = _mm512_sub_pd(load8(in + i), o), p1 = _mm512_sub_pd(load8(in + i + 8), o);
        a0 = _mm512_add_pd(a0, _mm512_abs_pd(p0));
        a1 = _mm512_add_pd(a1, _mm512_abs_pd(p1));
        const __m512d t0 = _mm512_mask_add_pd(p0, 0xF0, _mm512_shuffle_f64x2(p0, p0, 0x4E), p0);
        const __m512d t1 = _mm512_mask_add_pd(p1, 0xF0, _mm512_shuffle_f64x2(p1, p1, 0x4E), p1);
        const __m512d s0 = _mm512_add_pd(s, t0);
        s = _mm512_add_pd(s, _mm512_shuffle_f64x2(t0, t0, 0xEE));
        const __m512d s1 = _mm512_add_pd(s, t1);
        s = _mm512_add_pd(s, _mm512_shuffle_f64x2(t1, t1, 0xEE));
        const __m512d e0 = _mm512_add_pd(_mm512_loadu_pd(prev + i), s0);
        const __m512d e1 = _mm512_add_pd(_mm512_loadu_pd(prev + i + 8), s1);
        _mm512_storeu_pd(acc + i, e0);
        _mm512_storeu_pd(acc + i + 8, e1);
        m0 = _mm512_max_pd(_mm512_abs_pd(e0), m0);  // max_pd(new, m): NaN never replaces m
        m1 = _mm512_max_pd(_mm512_abs_pd(e1), m1);
        if constexpr (Mode != 0 && sizeof(Word) == 4) {
            const __m256 f0 = _mm512_cvtpd_ps(e0), f1 = _mm512_cvtpd_ps(e1);
            chunks.push(_mm512_inserti64x4(_mm512_castsi256_si512(_mm256_castps_si256(f0)), _mm256_castps_si256(f1), 1));
        } else if constexpr (Mode != 0) {
            chunks.push(_mm512_castpd_si512(e0));
            chunks.push(_mm512_castpd_si512(e1));
        }
    }
    if constexpr (Mode != 0) chunks.finish();
    alignas(64) double mm[16];
    _mm512_store_pd(mm, m0);
    _mm512_store_pd(mm + 8, m1);
    for (int l = 0; l < 16; ++l) track_max(mx + l % 4, mm[l]);
    _mm512_storeu_pd(abs, a0);
    _mm512_storeu_pd(abs + 8, a1);
    if (x < w) {
        double sv[4];
        _mm256_storeu_pd(sv, _mm512_castpd512_pd256(s));
        float_row_c4_from(in, prev, acc, out, x, w, off, sv, mx, abs);
    }
}

}  // namespace

void row_u8_u32_c1(const std::uint8_t* in, const std::uint32_t* prev, std::uint32_t* acc, std::uint32_t* out, int w,
                   std::uint32_t carry) {
    out ? row_impl<true>(in, prev, acc, out, w, carry) : row_impl<false>(in, prev, acc, out, w, carry);
}

// As avx2::totals_f32 (the same additions per value), eight values a step.
void totals_f32(const float* in, std::size_t stride, int rows, double* tot, std::size_t n, const double* off, int c) {
    const __m512d o = c == 1 ? _mm512_set1_pd(off[0])
                             : c == 2 ? _mm512_setr_pd(off[0], off[1], off[0], off[1], off[0], off[1], off[0], off[1])
                                      : _mm512_broadcast_f64x4(_mm256_loadu_pd(off));
    for (int y = 0; y < rows; y += 4) {
        const int g = std::min(4, rows - y);
        const float* r = in + std::size_t(y) * stride;
        std::size_t x = 0;
        for (; x + 8 <= n; x += 8) {
            __m512d t = _mm512_sub_pd(load8(r + x), o);
            if (g >= 2) t = _mm512_add_pd(t, _mm512_sub_pd(load8(r + stride + x), o));
            if (g == 3) t = _mm512_add_pd(t, _mm512_sub_pd(load8(r + 2 * stride + x), o));
            if (g == 4)
                t = _mm512_add_pd(t, _mm512_add_pd(_mm512_sub_pd(load8(r + 2 * stride + x), o),
                                                   _mm512_sub_pd(load8(r + 3 * stride + x), o)));
            _mm512_storeu_pd(tot + x, _mm512_add_pd(_mm512_loadu_pd(tot + x), t));
        }
        if (x < n) float_totals_group(r + x, stride, g, tot + x, n - x, off, c, x);
    }
}

template <class Word>
void row_f32_c4(const float* in, const double* prev, double* acc, Word* out, int w, const double* off, double* mx,
                double* abs, bool stream) {
    if (!out) return row_f32_c4_impl<0, 0>(in, prev, acc, out, w, off, mx, abs);
    auto go = [&]<int Mode>() {
        switch ((64 - (reinterpret_cast<std::uintptr_t>(out) & 63)) & 63) {  // entries are 16-byte aligned
            case 0: return row_f32_c4_impl<Mode, 0>(in, prev, acc, out, w, off, mx, abs);
            case 16: return row_f32_c4_impl<Mode, 4>(in, prev, acc, out, w, off, mx, abs);
            case 32: return row_f32_c4_impl<Mode, 8>(in, prev, acc, out, w, off, mx, abs);
            default: return row_f32_c4_impl<Mode, 12>(in, prev, acc, out, w, off, mx, abs);
        }
    };
    stream ? go.template operator()<2>() : go.template operator()<1>();
}

template void row_f32_c4<float>(const float*, const double*, double*, float*, int, const double*, double*, double*, bool);
template void row_f32_c4<double>(const float*, const double*, double*, double*, int, const double*, double*, double*, bool);

}  // namespace parvo::detail::kernels::avx512

#if defined(__clang__)
#pragma clang attribute pop
#endif
