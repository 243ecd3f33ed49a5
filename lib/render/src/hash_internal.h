// A 32-bit integer mix (Wang/Jenkins style) for per-brick and per-sample seeds: not a public header.
#pragma once
#include <cstdint>

namespace parvo::detail {

inline std::uint32_t hash32(std::uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

}  // namespace parvo::detail
