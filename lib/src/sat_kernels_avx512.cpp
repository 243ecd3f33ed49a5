// AVX-512 version of the 8-bit, one-channel row kernel (the case where the table build is
// closest to memory bandwidth): 32 texels per step, their prefix in 16-bit lanes (32 * 255
// fits), widened once. Exact integers: any order of additions gives the same table.
#include "sat_kernels.h"

#include <immintrin.h>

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

}  // namespace

void row_u8_u32_c1(const std::uint8_t* in, const std::uint32_t* prev, std::uint32_t* acc, std::uint32_t* out, int w,
                   std::uint32_t carry) {
    out ? row_impl<true>(in, prev, acc, out, w, carry) : row_impl<false>(in, prev, acc, out, w, carry);
}

}  // namespace parvo::detail::kernels::avx512

#if defined(__clang__)
#pragma clang attribute pop
#endif
