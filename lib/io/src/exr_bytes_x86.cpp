// SSE2 (every x86-64) for exr_bytes.h: the byte loops were as slow as the inflate and the deflate.
#include "exr_bytes.h"

#include <emmintrin.h>

namespace parvo::detail::exr_bytes {

// The running sum inside a register by shifted adds, carried from the previous register.
std::size_t undo_predictor(unsigned char* s, std::size_t n) {
    std::size_t i = 1;
    if (n < 17) return i;
    const __m128i bias = _mm_set1_epi8(char(-128));
    __m128i carry = _mm_set1_epi8(char(s[0]));
    for (; i + 16 <= n; i += 16) {
        __m128i x = _mm_add_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i)), bias);
        x = _mm_add_epi8(x, _mm_slli_si128(x, 1));
        x = _mm_add_epi8(x, _mm_slli_si128(x, 2));
        x = _mm_add_epi8(x, _mm_slli_si128(x, 4));
        x = _mm_add_epi8(x, _mm_slli_si128(x, 8));
        x = _mm_add_epi8(x, carry);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(s + i), x);
        const __m128i last = _mm_srli_si128(x, 15);  // byte 15 to every lane
        const __m128i l2 = _mm_unpacklo_epi8(last, last);
        carry = _mm_shuffle_epi32(_mm_unpacklo_epi16(l2, l2), 0);
    }
    return i;
}

std::size_t interleave(const unsigned char* s, std::size_t half, std::size_t n, unsigned char* out) {
    std::size_t k = 0;
    for (; k + 16 <= n / 2; k += 16) {
        const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + k));
        const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + half + k));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * k), _mm_unpacklo_epi8(a, b));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * k + 16), _mm_unpackhi_epi8(a, b));
    }
    return k;
}

std::size_t split(const unsigned char* data, std::size_t half, std::size_t n, unsigned char* s) {
    std::size_t k = 0;
    const __m128i low = _mm_set1_epi16(0x00ff);
    for (; k + 16 <= n / 2; k += 16) {
        const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(data + 2 * k));
        const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(data + 2 * k + 16));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(s + k), _mm_packus_epi16(_mm_and_si128(a, low), _mm_and_si128(b, low)));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(s + half + k), _mm_packus_epi16(_mm_srli_epi16(a, 8), _mm_srli_epi16(b, 8)));
    }
    return k;
}

// Backwards, so each byte still sees its unchanged predecessor.
std::size_t delta(unsigned char* s, std::size_t n) {
    std::size_t i = n;
    const __m128i bias = _mm_set1_epi8(char(-128));
    for (; i >= 17; i -= 16) {  // bytes i-16 .. i-1, predecessors i-17 .. i-2
        const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i - 16));
        const __m128i p = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i - 17));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(s + i - 16), _mm_add_epi8(_mm_sub_epi8(x, p), bias));
    }
    return i;
}

}  // namespace parvo::detail::exr_bytes
