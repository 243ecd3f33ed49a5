// Shared by texture.cpp and sample.cpp: texel indices from unbounded coordinates.
#pragma once
#include <parvo/filter.h>

#include <algorithm>
#include <cmath>

namespace parvo::detail {

// Integer-valued coordinate i (any magnitude) -> texel index in [0, n), -1 for black. Reduced
// in floating point first so a huge coordinate never overflows the int conversion.
template <class T>
inline int wrap_coord(T i, int n, WrapMode m) {
    if (std::isnan(i)) i = 0;
    if (m == WrapMode::periodic || m == WrapMode::mirror) {
        const T p = m == WrapMode::periodic ? T(n) : T(2) * T(n);
        i -= p * std::floor(i / p);
    } else {
        i = std::clamp(i, T(-2), T(n) + T(1));
    }
    return wrap_index(int(i), n, m);
}

}  // namespace parvo::detail
