// Shared by the noise sources only: the lattice hash, the normalisation constants, the SIMD level.
#pragma once
#include <parvo/noise.h>

#include <cmath>
#include <cstdint>

namespace parvo::detail {

// Odd 64-bit multipliers (golden ratio, xxHash primes): lattice points spread over 2^64
// before the finaliser mixes them.
inline constexpr std::uint64_t kHashX = 0x9E3779B97F4A7C15ull;
inline constexpr std::uint64_t kHashY = 0xC2B2AE3D27D4EB4Full;
inline constexpr std::uint64_t kHashZ = 0x165667B19E3779F9ull;

// MurmurHash3's 64-bit finaliser: full avalanche in two multiplications.
inline std::uint64_t fmix64(std::uint64_t h) {
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ull;
    h ^= h >> 33;
    return h;
}

// Top 24 bits as a float in [-1, 1), exactly representable.
inline float lattice_value(std::uint64_t h) {
    return float(std::int32_t(h >> 40) - (1 << 23)) * (1.0f / 8388608.0f);
}

// One of 12 gradients from the top 32 bits, without modulo bias beyond 2^-32.
inline int gradient_index(std::uint64_t h) { return int(((h >> 32) * 12u) >> 32); }

// Which kernels run: 2 AVX-512, 1 AVX2, 0 baseline (after noise_simd(), PARVO_NO_SIMD and
// PARVO_NO_AVX512). Solid sums follow the noise's choice, so noise_simd(false) tests both.
int simd_level();

// Raw interpolant bound per NoiseType (order of the enum); see noise_range() in noise_octaves.cpp.
inline constexpr double kRawBound[4] = {1.0, 0.909, 1.405, 1.0363539};

// Octave weight (noise.h, octave_weight) inline, so row loops vectorise.
inline double octave_weight_inline(double f, double w) {
    const double q = f * w, q1 = 1.0 / kNyquistCells, q0 = 0.5 * q1;
    const double t = (q1 - q) / (q1 - q0);
    const double s = t * t * (3.0 - 2.0 * t);
    return q < q1 ? (q <= q0 ? 1.0 : s) : 0.0;  // NaN: 0
}

// sin(2π·t) from basic operations, branch-free: floor by the 1.5·2^52 rounding trick (beyond
// 2^51 every t is a multiple of ½, where the sine is 0), reduction to [-¼, ¼], Taylor to t^19.
inline double sin_turns_inline(double t) {
    constexpr double kRound = 6755399441055744.0, kBig = 2251799813685248.0;
    const bool small = std::fabs(t) < kBig;  // false for NaN and infinities too
    const double tc = small ? t : 0.0;
    double fl = (tc + kRound) - kRound;
    fl = fl > tc ? fl - 1.0 : fl;
    double r = tc - fl;              // [0, 1)
    r = r >= 0.5 ? r - 1.0 : r;      // [-1/2, 1/2)
    r = r > 0.25 ? 0.5 - r : r;      // sin(π - x) = sin x
    r = r < -0.25 ? -0.5 - r : r;
    const double x = 6.283185307179586 * r, x2 = x * x;  // |x| <= π/2
    double s = 1.0 / 121645100408832000.0;
    s = s * x2 - 1.0 / 355687428096000.0;
    s = s * x2 + 1.0 / 1307674368000.0;
    s = s * x2 - 1.0 / 6227020800.0;
    s = s * x2 + 1.0 / 39916800.0;
    s = s * x2 - 1.0 / 362880.0;
    s = s * x2 + 1.0 / 5040.0;
    s = s * x2 - 1.0 / 120.0;
    s = s * x2 + 1.0 / 6.0;
    const double v = x - (x * x2) * s;
    return small ? v : (t - t == 0 ? 0.0 : t - t);  // NaN for NaN and infinities
}

}  // namespace parvo::detail
