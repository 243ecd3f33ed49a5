// Vector kernels: AVX2 chosen at run time on x86-64 (resample_avx2.cpp, convert_avx2.cpp), NEON
// on arm64 (resample_neon.cpp, convert_neon.cpp). Each gives the same bits as the scalar code it
// replaces, so outputs depend neither on the machine nor on the architecture.
#pragma once
#include <cstddef>
#include <cstdint>

namespace parvo::detail::simd {

bool available();  // AVX2 (so F16C) or arm64, and PARVO_NO_SIMD is not set (tests set it)

// out[i] = the value of half bits in[i] (exact, as Imath::half's table).
void half_to_float(const std::uint16_t* in, float* out, std::size_t n);

// out[i] = the half bits of in[i] as Imath's scalar imath_float_to_half gives them (rounded to
// nearest even; NaNs keep their top mantissa bits, not quietened as F16C would).
void float_to_half(const float* in, std::uint16_t* out, std::size_t n);

}  // namespace parvo::detail::simd
