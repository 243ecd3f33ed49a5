// Half to float and back with arm64's FCVT, 4 values per instruction. The hardware rounds to
// nearest even like Imath; it quietens NaNs, which Imath does not, so NaN lanes take Imath's bits
// (as convert_avx2.cpp does on x86-64).
#include <parvo/detail/simd.h>

#include <Imath/half.h>
#include <arm_neon.h>

#include <cstdlib>

namespace parvo::detail::simd {

// NEON is part of every arm64 CPU; PARVO_NO_SIMD forces the scalar loops (tests).
bool available() {
    static const bool on = !std::getenv("PARVO_NO_SIMD");
    return on;
}

namespace {
bool any_nan_half(uint16x4_t h) {
    return vget_lane_u64(vreinterpret_u64_u16(vcgt_u16(vand_u16(h, vdup_n_u16(0x7fff)), vdup_n_u16(0x7c00))), 0) != 0;
}
bool any_nan(float32x4_t x) {
    return vgetq_lane_u64(vreinterpretq_u64_u32(vmvnq_u32(vceqq_f32(x, x))), 0) != 0 ||
           vgetq_lane_u64(vreinterpretq_u64_u32(vmvnq_u32(vceqq_f32(x, x))), 1) != 0;
}
}  // namespace

void half_to_float(const std::uint16_t* in, float* out, std::size_t n) {
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4) {
        const uint16x4_t h = vld1_u16(in + i);
        vst1q_f32(out + i, vcvt_f32_f16(vreinterpret_f16_u16(h)));
        if (any_nan_half(h))
            for (std::size_t k = i; k < i + 4; ++k) out[k] = float(Imath::half(Imath::half::FromBits, in[k]));
    }
    for (; i < n; ++i) out[i] = float(Imath::half(Imath::half::FromBits, in[i]));
}

void float_to_half(const float* in, std::uint16_t* out, std::size_t n) {
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4) {
        const float32x4_t x = vld1q_f32(in + i);
        vst1_u16(out + i, vreinterpret_u16_f16(vcvt_f16_f32(x)));
        if (any_nan(x))
            for (std::size_t k = i; k < i + 4; ++k)
                if (in[k] != in[k]) out[k] = imath_float_to_half(in[k]);
    }
    for (; i < n; ++i) out[i] = imath_float_to_half(in[i]);
}

}  // namespace parvo::detail::simd
