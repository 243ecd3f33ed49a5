// Shared by the noise sources only: the lattice hash and the normalisation constants.
#pragma once
#include <parvo/noise.h>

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

// Raw interpolant bound per NoiseType (order of the enum); see noise_range() in noise_octaves.cpp.
inline constexpr double kRawBound[4] = {1.0, 0.909, 1.405, 1.0363539};

}  // namespace parvo::detail
