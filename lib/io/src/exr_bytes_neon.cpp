// NEON (every arm64) for exr_bytes.h, the same steps as exr_bytes_x86.cpp; vld2/vst2 do the
// byte split and interleave in one instruction each.
#include "exr_bytes.h"

#include <arm_neon.h>

namespace parvo::detail::exr_bytes {

std::size_t undo_predictor(unsigned char* s, std::size_t n) {
    std::size_t i = 1;
    if (n < 17) return i;
    const uint8x16_t bias = vdupq_n_u8(128), zero = vdupq_n_u8(0);
    uint8x16_t carry = vdupq_n_u8(s[0]);
    for (; i + 16 <= n; i += 16) {
        uint8x16_t x = vaddq_u8(vld1q_u8(s + i), bias);
        x = vaddq_u8(x, vextq_u8(zero, x, 15));  // lane j += lane j-1
        x = vaddq_u8(x, vextq_u8(zero, x, 14));
        x = vaddq_u8(x, vextq_u8(zero, x, 12));
        x = vaddq_u8(x, vextq_u8(zero, x, 8));
        x = vaddq_u8(x, carry);
        vst1q_u8(s + i, x);
        carry = vdupq_laneq_u8(x, 15);
    }
    return i;
}

std::size_t interleave(const unsigned char* s, std::size_t half, std::size_t n, unsigned char* out) {
    std::size_t k = 0;
    for (; k + 16 <= n / 2; k += 16) vst2q_u8(out + 2 * k, (uint8x16x2_t{{vld1q_u8(s + k), vld1q_u8(s + half + k)}}));
    return k;
}

std::size_t split(const unsigned char* data, std::size_t half, std::size_t n, unsigned char* s) {
    std::size_t k = 0;
    for (; k + 16 <= n / 2; k += 16) {
        const uint8x16x2_t v = vld2q_u8(data + 2 * k);
        vst1q_u8(s + k, v.val[0]);
        vst1q_u8(s + half + k, v.val[1]);
    }
    return k;
}

std::size_t delta(unsigned char* s, std::size_t n) {
    std::size_t i = n;
    const uint8x16_t bias = vdupq_n_u8(128);
    for (; i >= 17; i -= 16)  // bytes i-16 .. i-1, predecessors i-17 .. i-2
        vst1q_u8(s + i - 16, vaddq_u8(vsubq_u8(vld1q_u8(s + i - 16), vld1q_u8(s + i - 17)), bias));
    return i;
}

}  // namespace parvo::detail::exr_bytes
